// Simulated subjects (see subject_gen.hpp).
#include "drivers/sim/subject_gen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "drivers/sim/session.hpp"

namespace graspd::drivers::sim {
namespace {

// The flat-hand and fist angles of a typical glove wearer (rad, 22-sensor order): from S01's calibration.
constexpr std::array<double, 22> kFlatRad = {0.0315, 0.0242, -0.0226, 0.1568, 0.0248, -0.0262, 0.0218, 0.0122,
                                             0.0258, -0.0222, 0.0496, 0.0238, -0.0254, 0.0108, 0.0427, 0.0117,
                                             0.0250, 0.0106, 0.0512, -0.0089, 0.0, 0.0};
constexpr std::array<double, 22> kFistRad = {0.5985, 0.4961, 0.5989, 0.0980, 1.4012, 1.5982, 1.0028, 1.4030,
                                             1.5996, 0.9990, -0.0062, 1.4042, 1.6002, 1.0044, -0.0061, 1.4040,
                                             1.6000, 0.9964, -0.0064, 0.3026, 0.0, 0.0};

double round_to(double v, double step) { return std::round(v / step) * step; }

void make_glove(core::GloveCalibration& g, SimRandom& rng) {
  g.sensors = 22;
  g.offset.resize(22);
  g.gain_rad.resize(22);
  g.flat_raw.resize(22);
  g.fist_raw.resize(22);
  for (std::size_t i = 0; i < 22; ++i) {
    const bool abduction = i == 3 || i == 10 || i == 14 || i == 18;
    const bool wrist = i >= 20;
    g.offset[i] = std::round(abduction || wrist ? rng.uniform(110, 130) : rng.uniform(50, 85));
    g.gain_rad[i] = round_to((abduction ? 0.0063 : 0.0115) * rng.uniform(0.9, 1.1), 1e-5);
    const double flat = kFlatRad[i] + rng.uniform(-0.03, 0.03) * (wrist ? 0.0 : 1.0);
    const double fist = kFistRad[i] * rng.uniform(0.92, 1.05) + (wrist ? 0.0 : rng.uniform(-0.02, 0.02));
    g.flat_raw[i] = std::clamp(std::round(g.offset[i] + flat / g.gain_rad[i]), 1.0, 255.0);
    g.fist_raw[i] = std::clamp(std::round(g.offset[i] + fist / g.gain_rad[i]), 1.0, 255.0);
  }
}

}  // namespace

GraspObject object_for(const core::Subject& subject, const core::Vec3& size_m) {
  const double toward_midline = subject.hand == core::Hand::right ? -0.06 : 0.06;
  GraspObject o;
  o.center_m = subject.arm.shoulder_m + core::Vec3{toward_midline, -0.40, -0.25};
  o.size_m = size_m;
  o.margin_m = default_grasp_margin_m(size_m);
  return o;
}

core::Result<SimulatedSubject> make_simulated_subject(int index, std::uint64_t seed) {
  SimRandom rng(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(index) * 7919 + 17);
  SimulatedSubject s;
  char id[16];
  std::snprintf(id, sizeof id, "P%02d", index + 1);
  core::Subject& subj = s.subject;
  subj.id = id;
  subj.hand = core::Hand::right;
  const double scale = rng.uniform(0.92, 1.08);
  subj.arm.shoulder_m = {round_to(rng.uniform(0.16, 0.21), 1e-3), round_to(rng.uniform(-0.02, 0.02), 1e-3),
                         round_to(1.40 * scale, 1e-3)};
  subj.arm.upper_arm_m = round_to(0.30 * scale * rng.uniform(0.97, 1.03), 1e-3);
  subj.arm.forearm_m = round_to(0.25 * scale * rng.uniform(0.97, 1.03), 1e-3);
  subj.arm.hand_m = round_to(0.19 * scale * rng.uniform(0.96, 1.04), 1e-3);
  subj.exo.offset.resize(7);
  subj.exo.gain_deg.resize(7);
  for (std::size_t c = 0; c < 7; ++c) {
    subj.exo.offset[c] = std::round(rng.uniform(1980, 2110));
    subj.exo.gain_deg[c] = round_to(0.088 * rng.uniform(0.985, 1.015), 1e-4);
  }
  make_glove(subj.glove, rng);
  if (auto ok = core::validate_subject(subj); !ok) return core::make_error("sim: subject " + subj.id + ": " + ok.error().message);

  SubjectStyle& st = s.style;
  st.reach_s = rng.uniform(0.85, 1.25);
  st.return_s = st.reach_s * rng.uniform(1.0, 1.2);
  st.hold_s = rng.uniform(0.3, 0.5);
  st.rest_s = rng.uniform(0.2, 0.35);
  st.peak_fraction = rng.uniform(0.60, 0.70);
  st.peak_margin_m = rng.uniform(0.02, 0.04);
  st.approach_m = rng.uniform(0.03, 0.07);
  st.lift_m = rng.uniform(0.01, 0.05);
  st.swivel_deg = rng.uniform(15, 35);
  st.pronation_deg = rng.uniform(20, 40);
  st.wrist_flexion_deg = rng.uniform(-15, -5);
  st.rest_closure = rng.uniform(0.35, 0.5);
  st.enclose_s = rng.uniform(0.12, 0.20);
  s.object = object_for(subj);
  return s;
}

}  // namespace graspd::drivers::sim
