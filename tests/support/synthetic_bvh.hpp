// A BVH take the tests write themselves, with known answers: a right arm hanging straight down whose hand has five
// fingers of three joints each (knuckle 8 cm below the hand, bones of 4, 3 and 2 cm, End Sites), reaching forward
// 30 cm toward an object and back `reaches` times while every finger joint flexes about its X axis by a known angle,
// and the TOML joint map for it. Units cm, Y up: in the lab frame the shoulder is at (−0.2, 0.3c, 1.4) m and the
// wrist at (−0.2, 0.3c, 0.85) m for closure c, the object at (−0.2, 0.45, 0.85) m.
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace graspd::testing {

inline const char* const kFingers[5] = {"Thumb", "Index", "Middle", "Ring", "Little"};
inline const double kFingerX[5] = {4.0, 2.5, 0.5, -1.5, -3.5};  // knuckle offsets from the hand joint, cm
// Closure 0 → 1 → 0 per reach; the body moves forward by 30 cm times the same profile.
struct Motion {
  std::vector<double> closure;
  std::size_t reaches = 0;
};

inline Motion motion(int reaches) {
  Motion m;
  m.reaches = static_cast<std::size_t>(reaches);
  const auto hold = [&](int n, double v) {
    for (int i = 0; i < n; ++i) m.closure.push_back(v);
  };
  const auto ramp = [&](int n, double from, double to) {
    for (int i = 0; i < n; ++i) m.closure.push_back(from + (to - from) * (1 - std::cos(std::numbers::pi * i / n)) / 2);
  };
  hold(80, 0.0);
  for (int r = 0; r < reaches; ++r) {
    ramp(100, 0.0, 1.0);
    hold(50, 1.0);
    ramp(100, 1.0, 0.0);
    hold(80, 0.0);
  }
  return m;
}

// Degrees of finger f's joint j at closure c.
inline double finger_deg(std::size_t f, std::size_t j, double c) { return (10.0 + 15.0 * j + 4.0 * f) * c; }

inline std::string synthetic_bvh(const Motion& m) {
  std::ostringstream o;
  o << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation "
       "Xrotation\n"
       " JOINT RightArm\n {\n  OFFSET -20 140 0\n  CHANNELS 3 Zrotation Yrotation Xrotation\n"
       "  JOINT RightForeArm\n  {\n   OFFSET 0 -30 0\n   CHANNELS 3 Zrotation Yrotation Xrotation\n"
       "   JOINT RightHand\n   {\n    OFFSET 0 -25 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n";
  for (int f = 0; f < 5; ++f) {
    o << "    JOINT R" << kFingers[f] << "1\n    {\n     OFFSET " << kFingerX[f] << " -8 0\n"
      << "     CHANNELS 3 Zrotation Yrotation Xrotation\n     JOINT R" << kFingers[f]
      << "2\n     {\n      OFFSET 0 -4 0\n"
      << "      CHANNELS 3 Zrotation Yrotation Xrotation\n      JOINT R" << kFingers[f] << "3\n      {\n"
      << "       OFFSET 0 -3 0\n       CHANNELS 3 Zrotation Yrotation Xrotation\n"
      << "       End Site\n       {\n        OFFSET 0 -2 0\n       }\n      }\n     }\n    }\n";
  }
  o << "   }\n  }\n }\n}\nMOTION\nFrames: " << m.closure.size() << "\nFrame Time: 0.01\n";
  o.precision(9);
  for (double c : m.closure) {
    o << "0 0 " << -30.0 * c << " 0 0 0  0 0 0  0 0 0  0 0 0";
    for (std::size_t f = 0; f < 5; ++f) {
      for (std::size_t j = 0; j < 3; ++j) o << "  0 0 " << finger_deg(f, j, c);
    }
    o << "\n";
  }
  return o.str();
}

inline std::string synthetic_map() {
  std::string s =
      "[take]\nname = \"syn\"\nsubject = \"S01\"\nunit_m = 0.01\nup = \"y\"\n"
      "[arm]\nshoulder = \"RightArm\"\nelbow = \"RightForeArm\"\nwrist = \"RightHand\"\n[hand]\n";
  const char* keys[5] = {"thumb", "index", "middle", "ring", "little"};
  for (int f = 0; f < 5; ++f) {
    s +=
        std::string(keys[f]) + " = [\"R" + kFingers[f] + "1\", \"R" + kFingers[f] + "2\", \"R" + kFingers[f] + "3\"]\n";
  }
  s += "flexion_axis = \"x\"\n[object]\nname = \"box\"\ncenter_m = [-0.2, 0.45, 0.85]\nsize_m = [0.06, 0.06, 0.06]\n";
  return s;
}

}  // namespace graspd::testing
