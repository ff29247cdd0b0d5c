// Exports: the BVH skeleton, read back and posed by forward kinematics, reproduces every recorded keypoint;
// the CSV has one row a frame with the fused values; the SVG plot marks what it says it marks.
#include "recorder/clip_export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include "core/geometry.hpp"
#include "recorder/clip_plot.hpp"

namespace graspd::recorder {
namespace {

using core::Vec3;

// A reaching arm: shoulder fixed, elbow and wrist swinging, fingers curling (tips move relative to the palm).
std::vector<v1::ClipFrame> reach(int n) {
  std::vector<v1::ClipFrame> frames;
  for (int i = 0; i < n; ++i) {
    const double a = 0.03 * i, b = 0.02 * i;
    const Vec3 s{0.0, 0.0, 1.4};
    const Vec3 e = s + Vec3{0.30 * std::sin(a) * std::cos(b), 0.30 * std::sin(a) * std::sin(b), -0.30 * std::cos(a)};
    const Vec3 w = e + 0.25 * core::unit_or_zero(Vec3{std::sin(2 * a), 0.2, -std::cos(2 * a)});  // rigid forearm
    v1::ClipFrame f;
    f.set_t_ns(1'000'000'000 + i * 8'333'333);
    const auto add = [](google::protobuf::RepeatedField<double>* dst, const Vec3& p) {
      dst->Add(p.x);
      dst->Add(p.y);
      dst->Add(p.z);
    };
    add(f.mutable_shoulder(), s);
    add(f.mutable_elbow(), e);
    add(f.mutable_wrist(), w);
    for (int k = 0; k < 8; ++k) {
      const double curl = 0.5 + 0.4 * std::sin(0.05 * i + k);
      const Vec3 p = w + Vec3{0.02 * (k - 4), 0.01 * k * curl, -0.08 - 0.1 * curl * (k < 5 ? 1 : 0.2)};
      add(k < 5 ? f.mutable_fingertips() : f.mutable_palm(), p);
    }
    for (int k = 0; k < 22; ++k) f.add_hand_rad(0.01 * k * i);
    f.set_cf(0.5 + 0.5 * std::cos(0.05 * i));
    frames.push_back(f);
  }
  return frames;
}

struct Joint {
  std::string name;
  int parent = -1;
  Vec3 offset;
  std::vector<std::string> channels;
};

struct Bvh {
  std::vector<Joint> joints;
  std::vector<std::vector<double>> frames;
  double frame_time = 0;
};

Bvh parse_bvh(const std::string& text) {
  std::istringstream in(text);
  Bvh bvh;
  std::vector<int> stack;
  std::string tok;
  bool end_site = false;
  while (in >> tok && tok != "MOTION") {
    if (tok == "ROOT" || tok == "JOINT") {
      Joint j;
      in >> j.name;
      j.parent = stack.empty() ? -1 : stack.back();
      bvh.joints.push_back(j);
    } else if (tok == "End") {
      in >> tok;
      end_site = true;
    } else if (tok == "{") {
      stack.push_back(end_site ? -2 : static_cast<int>(bvh.joints.size()) - 1);
    } else if (tok == "}") {
      if (stack.back() == -2) end_site = false;
      stack.pop_back();
    } else if (tok == "OFFSET") {
      Vec3 o;
      in >> o.x >> o.y >> o.z;
      if (!end_site) bvh.joints.back().offset = o;
    } else if (tok == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int i = 0; i < n; ++i) {
        in >> tok;
        bvh.joints.back().channels.push_back(tok);
      }
    }
  }
  int frames = 0;
  in >> tok >> frames >> tok >> tok >> bvh.frame_time;
  std::size_t nch = 0;
  for (const auto& j : bvh.joints) nch += j.channels.size();
  for (int f = 0; f < frames; ++f) {
    std::vector<double> v(nch);
    for (auto& x : v) in >> x;
    bvh.frames.push_back(v);
  }
  return bvh;
}

using M = std::array<double, 9>;
M mul(const M& a, const M& b) {
  M r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i * 3 + j] += a[i * 3 + k] * b[k * 3 + j];
  return r;
}
Vec3 rotate(const M& a, const Vec3& v) {
  return {a[0] * v.x + a[1] * v.y + a[2] * v.z, a[3] * v.x + a[4] * v.y + a[5] * v.z,
          a[6] * v.x + a[7] * v.y + a[8] * v.z};
}
M rot(char axis, double deg) {
  const double r = deg * 3.14159265358979323846 / 180.0, c = std::cos(r), s = std::sin(r);
  if (axis == 'X') return {1, 0, 0, 0, c, -s, 0, s, c};
  if (axis == 'Y') return {c, 0, s, 0, 1, 0, -s, 0, c};
  return {c, -s, 0, s, c, 0, 0, 0, 1};
}

// World positions of every joint for one frame: the standard BVH forward kinematics.
std::map<std::string, Vec3> pose(const Bvh& bvh, const std::vector<double>& values) {
  std::vector<M> rw(bvh.joints.size());
  std::vector<Vec3> pw(bvh.joints.size());
  std::map<std::string, Vec3> out;
  std::size_t c = 0;
  for (std::size_t i = 0; i < bvh.joints.size(); ++i) {
    const Joint& j = bvh.joints[i];
    Vec3 t = j.offset;
    M r{1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (const auto& ch : j.channels) {
      const double v = values[c++];
      if (ch == "Xposition") t.x += v;
      if (ch == "Yposition") t.y += v;
      if (ch == "Zposition") t.z += v;
      if (ch.size() == 9 && ch.substr(1) == "rotation") r = mul(r, rot(ch[0], v));
    }
    const M parent_r = j.parent < 0 ? M{1, 0, 0, 0, 1, 0, 0, 0, 1} : rw[static_cast<std::size_t>(j.parent)];
    const Vec3 parent_p = j.parent < 0 ? Vec3{} : pw[static_cast<std::size_t>(j.parent)];
    pw[i] = parent_p + rotate(parent_r, t);
    rw[i] = mul(parent_r, r);
    out[j.name] = pw[i];
  }
  return out;
}

Vec3 lab_to_bvh_cm(const google::protobuf::RepeatedField<double>& v, int i) {
  return Vec3{v[3 * i], v[3 * i + 2], -v[3 * i + 1]} * 100.0;
}

TEST(ClipExport, BvhForwardKinematicsReproducesEveryKeypoint) {
  const auto frames = reach(120);
  std::ostringstream out;
  write_bvh(out, frames);
  const Bvh bvh = parse_bvh(out.str());
  ASSERT_EQ(bvh.joints.size(), 11u);
  ASSERT_EQ(bvh.frames.size(), frames.size());
  EXPECT_NEAR(bvh.frame_time, 0.008333333, 1e-8);
  double worst_cm = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto p = pose(bvh, bvh.frames[f]);
    const auto check = [&](const std::string& joint, const Vec3& want) {
      worst_cm = std::max(worst_cm, core::distance(p.at(joint), want));
    };
    check("Shoulder", lab_to_bvh_cm(frames[f].shoulder(), 0));
    check("Elbow", lab_to_bvh_cm(frames[f].elbow(), 0));
    check("Wrist", lab_to_bvh_cm(frames[f].wrist(), 0));
    for (int k = 0; k < 5; ++k) check(kBvhHandJoints[k], lab_to_bvh_cm(frames[f].fingertips(), k));
    for (int k = 0; k < 3; ++k) check(kBvhHandJoints[5 + k], lab_to_bvh_cm(frames[f].palm(), k));
  }
  EXPECT_LT(worst_cm, 1e-3) << "positions are printed to 1e-6 cm; rotations to 1e-6 degrees";
}

TEST(ClipExport, CsvHasAHeaderAndOneRowPerFrame) {
  const auto frames = reach(5);
  std::ostringstream out;
  write_csv(out, frames);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t_ns,shoulder_x,shoulder_y,shoulder_z,elbow_x", 0), 0u);
  const auto columns = std::count(line.begin(), line.end(), ',') + 1;
  EXPECT_EQ(columns, 1 + 9 + 15 + 9 + 22 + 2);
  int rows = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ',') + 1, columns);
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(frames[static_cast<std::size_t>(rows)].t_ns()));
    ++rows;
  }
  EXPECT_EQ(rows, 5);
}

TEST(ClipPlot, SeriesAndMarks) {
  auto frames = reach(100);
  const PlotSeries s = plot_series(frames);
  ASSERT_EQ(s.t_s.size(), 100u);
  EXPECT_EQ(s.wrist_speed_mps[0], 0.0);
  const double dt = 8'333'333e-9;
  const Vec3 w0{frames[0].wrist(0), frames[0].wrist(1), frames[0].wrist(2)};
  const Vec3 w1{frames[1].wrist(0), frames[1].wrist(1), frames[1].wrist(2)};
  EXPECT_NEAR(s.wrist_speed_mps[1], core::distance(w0, w1) / dt, 1e-9);
  v1::TrialEvent start, stop, lost;
  start.set_kind(v1::TRIAL_EVENT_START);
  start.set_host_ns(frames[10].t_ns());
  stop.set_kind(v1::TRIAL_EVENT_STOP);
  stop.set_host_ns(frames[90].t_ns());
  lost.set_kind(v1::TRIAL_EVENT_DEVICE_LOST);
  lost.set_host_ns(frames[50].t_ns());
  const std::string svg = plot_svg(frames, {start, lost, stop}, 10, "t <1>");
  EXPECT_NE(svg.find("t &lt;1&gt;"), std::string::npos);
  EXPECT_NE(svg.find("class=\"trial\""), std::string::npos);
  EXPECT_NE(svg.find("class=\"fault\""), std::string::npos);
  const auto tags = svg.find("class=\"tags\"");
  ASSERT_NE(tags, std::string::npos);
  const std::string tag_path = svg.substr(tags, svg.find("/>", tags) - tags);
  EXPECT_EQ(std::count(tag_path.begin(), tag_path.end(), 'M'), 10);
}

}  // namespace
}  // namespace graspd::recorder
