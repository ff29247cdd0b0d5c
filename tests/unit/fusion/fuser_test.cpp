// Fusion against a known motion: wrist and cf match ground truth, times align, silence gives stale frames.
#include "fusion/fuser.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace graspd::fusion {
namespace {

using core::kNsPerMs;
using core::kNsPerSec;
using core::Nanos;

const std::string kFixtures = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/";

core::Subject subject(const char* name) {
  auto s = core::load_subject(kFixtures + name);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return s.ok() ? *s : core::Subject{};
}

// Ground truth: a reach (shoulder flexion, elbow, pronation swing smoothly) while the hand closes and opens.
core::ArmAngles true_arm(double t_s) {
  core::ArmAngles a;
  a[core::ArmAxis::shoulder_flexion] = core::deg_to_rad(40 + 30 * std::sin(2.1 * t_s));
  a[core::ArmAxis::shoulder_abduction] = core::deg_to_rad(15 + 10 * std::sin(1.3 * t_s));
  a[core::ArmAxis::shoulder_rotation] = core::deg_to_rad(10 * std::sin(0.9 * t_s));
  a[core::ArmAxis::elbow_flexion] = core::deg_to_rad(70 + 40 * std::sin(1.7 * t_s));
  a[core::ArmAxis::forearm_pronation] = core::deg_to_rad(20 * std::sin(1.1 * t_s));
  a[core::ArmAxis::wrist_flexion] = core::deg_to_rad(10 * std::sin(2.0 * t_s));
  return a;
}
double true_closure(double t_s) { return 0.5 - 0.5 * std::cos(1.5 * t_s); }  // 0 flat … 1 fist

struct Scenario {
  core::Subject subject;
  double glove_drift = 0.0, exo_drift = 0.0;  // device clock rate error
  Nanos jitter_ns = 0;                         // uniform ± arrival jitter
  Nanos exo_silent_from_ns = INT64_MAX, exo_silent_until_ns = INT64_MAX;
  Nanos start_ns = 3'000 * kNsPerSec;          // host time of the first sample
  double seconds = 20.0;
};

struct Event {
  Nanos arrival_ns;
  bool glove;
  core::GloveSample g;
  core::ExoSample e;
};

core::ExoSample exo_sample(const core::Subject& s, Nanos since_ns, std::int64_t k) {
  core::ExoSample x;
  x.counter = static_cast<std::uint16_t>(k);
  x.device_ns = k * (kNsPerSec / 120);
  x.channels = static_cast<std::uint8_t>(s.exo.channels());
  const core::ArmAngles a = true_arm(static_cast<double>(since_ns) / 1e9);
  for (std::size_t axis = 0; axis < core::kArmAxes; ++axis) {
    const std::size_t c = s.exo.channel[axis];
    x.raw[c] = static_cast<std::uint16_t>(std::lround(s.exo.offset[c] + core::rad_to_deg(a.rad[axis]) / s.exo.gain_deg[c]));
  }
  return x;
}

core::GloveSample glove_sample(const core::Subject& s, Nanos since_ns, double drift) {
  core::GloveSample g;
  const double c = true_closure(static_cast<double>(since_ns) / 1e9);
  g.sensors = static_cast<std::uint8_t>(s.glove.sensors);
  for (std::size_t i = 0; i < s.glove.sensors; ++i) {
    g.raw[i] = static_cast<std::uint16_t>(std::lround(s.glove.flat_raw[i] + c * (s.glove.fist_raw[i] - s.glove.flat_raw[i])));
  }
  const auto ticks = static_cast<std::int64_t>(static_cast<double>(since_ns) * (1 + drift) * 115200 / 1e9);
  g.device_ns = core::glove_ticks_to_ns(ticks);
  return g;
}

// Both streams in arrival order: exo at 120 Hz of its own clock, glove at 100 Hz of its own clock.
std::vector<Event> events(Scenario& sc) {
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<Nanos> jitter(-sc.jitter_ns, sc.jitter_ns);
  std::vector<Event> ev;
  const auto span = static_cast<Nanos>(sc.seconds * 1e9);
  for (std::int64_t k = 0;; ++k) {
    const auto t = static_cast<Nanos>(static_cast<double>(k * (kNsPerSec / 120)) / (1 + sc.exo_drift));
    if (t > span) break;
    if (t >= sc.exo_silent_from_ns && t < sc.exo_silent_until_ns) continue;
    Event e{sc.start_ns + t + jitter(rng) + 3 * kNsPerMs, false, {}, exo_sample(sc.subject, t, k)};
    e.e.host_ns = e.arrival_ns;
    ev.push_back(e);
  }
  for (std::int64_t k = 0;; ++k) {
    const auto t = static_cast<Nanos>(static_cast<double>(k * 10 * kNsPerMs) / (1 + sc.glove_drift));
    if (t > span) break;
    Event e{sc.start_ns + t + jitter(rng) + 3 * kNsPerMs, true, glove_sample(sc.subject, t, sc.glove_drift), {}};
    e.g.host_ns = e.arrival_ns;
    ev.push_back(e);
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.arrival_ns < b.arrival_ns; });
  return ev;
}

std::vector<FusedFrame> run(Fuser& fuser, const std::vector<Event>& ev) {
  std::vector<FusedFrame> out;
  for (const Event& e : ev) {
    if (e.glove) {
      fuser.add_glove(e.g);
    } else {
      fuser.add_exo(e.e);
    }
    fuser.poll(e.arrival_ns, out);
  }
  fuser.flush(out);
  return out;
}

struct Accuracy {
  double wrist_m = 0, cf = 0, time_ns = 0;
  std::size_t checked = 0;
};

// Compares frames after 2 s of warm-up with the truth at their true sample time. Both streams arrive 3 ms after
// sampling (plus jitter), which the clocks cannot know, so the time truth is the sample time + 3 ms.
Accuracy accuracy(const Scenario& sc, const Fuser& fuser, const std::vector<FusedFrame>& frames) {
  Accuracy a;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const FusedFrame& f = frames[k];
    const auto true_t = static_cast<Nanos>(static_cast<double>(static_cast<Nanos>(k) * 10 * kNsPerMs) / (1 + sc.glove_drift));
    if (true_t < 2 * kNsPerSec || f.stale) continue;
    const double ts = static_cast<double>(true_t) / 1e9;
    const core::ArmPose truth = core::arm_forward_kinematics(sc.subject.arm, sc.subject.hand, true_arm(ts));
    a.wrist_m = std::max(a.wrist_m, core::distance(f.wrist, truth.wrist));
    const core::GloveSample g = glove_sample(sc.subject, true_t, 0.0);
    const double cf = fuser.hand_model().convergence_factor(fuser.hand_model().handshape(g.values()));
    a.cf = std::max(a.cf, std::abs(f.cf - cf));
    a.time_ns = std::max(a.time_ns, std::abs(static_cast<double>(f.t_ns - (sc.start_ns + 3 * kNsPerMs + true_t))));
    ++a.checked;
  }
  return a;
}

TEST(Fuser, WithDriftAndJitterWristCfAndTimeMatchTheTruth) {
  for (const char* name : {"S01.toml", "S02.toml"}) {
    Scenario sc{subject(name)};
    sc.glove_drift = 200e-6;
    sc.exo_drift = -200e-6;
    sc.jitter_ns = 2 * kNsPerMs;
    FuserOptions o;
    o.max_delay_ns = 50 * kNsPerMs;
    auto fuser = Fuser::create(sc.subject, o);
    ASSERT_TRUE(fuser.ok()) << fuser.error().message;
    const std::vector<FusedFrame> frames = run(*fuser, events(sc));
    ASSERT_EQ(frames.size(), fuser->stats().glove_samples);
    const Accuracy a = accuracy(sc, *fuser, frames);
    std::printf("%s: max wrist error %.2f mm, cf error %.4f, time error %.3f ms over %zu frames\n", name,
                a.wrist_m * 1e3, a.cf, a.time_ns / 1e6, a.checked);
    EXPECT_GT(a.checked, 1700u) << name;
    EXPECT_LT(a.wrist_m, 0.005) << name;
    EXPECT_LT(a.cf, 0.02) << name;
    EXPECT_LT(a.time_ns, 1.0 * kNsPerMs) << name;
    EXPECT_EQ(fuser->stats().stale_frames, 0u);
    EXPECT_LT(fuser->stats().extrapolated_frames, 5u);  // waiting lets nearly every frame interpolate
  }
}

TEST(Fuser, WithoutWaitingFramesAreExtrapolatedFlaggedAndStillClose) {
  Scenario sc{subject("S01.toml")};
  auto fuser = Fuser::create(sc.subject);  // max_delay_ns = 0
  ASSERT_TRUE(fuser.ok());
  const std::vector<FusedFrame> frames = run(*fuser, events(sc));
  std::size_t extrapolated = 0;
  for (const FusedFrame& f : frames) extrapolated += f.extrapolated ? 1 : 0;
  EXPECT_GT(extrapolated, frames.size() / 2);
  EXPECT_EQ(extrapolated, fuser->stats().extrapolated_frames);
  EXPECT_LT(accuracy(sc, *fuser, frames).wrist_m, 0.005);
}

TEST(Fuser, ASilentExoskeletonMakesFramesStaleAndNothingIsInvented) {
  Scenario sc{subject("S01.toml")};
  sc.seconds = 6.0;
  sc.exo_silent_from_ns = 3 * kNsPerSec;
  sc.exo_silent_until_ns = 4 * kNsPerSec;
  FuserOptions o;
  o.max_delay_ns = 50 * kNsPerMs;
  auto fuser = Fuser::create(sc.subject, o);
  ASSERT_TRUE(fuser.ok());
  const std::vector<FusedFrame> frames = run(*fuser, events(sc));
  std::size_t stale = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const Nanos t = frames[k].t_ns - sc.start_ns - 3 * kNsPerMs;
    const bool in_silence = t > 3 * kNsPerSec + 25 * kNsPerMs && t < 4 * kNsPerSec - 25 * kNsPerMs;
    const bool near_truth = t < 3 * kNsPerSec || t > 4 * kNsPerSec;
    if (in_silence) {
      EXPECT_TRUE(frames[k].stale) << "frame " << k;
      EXPECT_EQ(frames[k].wrist, core::Vec3{});
    }
    if (near_truth) {
      EXPECT_FALSE(frames[k].stale) << "frame " << k;
    }
    stale += frames[k].stale ? 1 : 0;
    // The hand is the glove's own: present in every frame.
    EXPECT_TRUE(std::isfinite(frames[k].cf));
  }
  EXPECT_GE(stale, 90u);
  EXPECT_EQ(stale, fuser->stats().stale_frames);
}

TEST(Fuser, KeypointsHangFromTheWristWithinHandLength) {
  Scenario sc{subject("S01.toml")};
  sc.seconds = 3.0;
  auto fuser = Fuser::create(sc.subject, FuserOptions{});
  ASSERT_TRUE(fuser.ok());
  for (const FusedFrame& f : run(*fuser, events(sc))) {
    if (f.stale) continue;
    EXPECT_NEAR(core::distance(f.shoulder, f.elbow), sc.subject.arm.upper_arm_m, 1e-9);
    for (const core::Vec3& tip : f.fingertips) EXPECT_LE(core::distance(tip, f.wrist), sc.subject.arm.hand_m + 1e-9);
  }
}

TEST(Fuser, TheWristSourceChoosesWhichJointAnglesTiltTheHand) {
  const core::Subject s = subject("S01.toml");
  core::ExoSample e;
  e.channels = 7;
  for (std::size_t c = 0; c < 7; ++c) e.raw[c] = static_cast<std::uint16_t>(s.exo.offset[c]);
  e.raw[5] = static_cast<std::uint16_t>(s.exo.offset[5] + 90.0 / s.exo.gain_deg[5]);  // exo wrist flexed ~90°
  core::Handshape flat{};
  for (WristSource w : {WristSource::glove, WristSource::exo}) {
    FuserOptions o;
    o.wrist = w;
    auto fuser = Fuser::create(s, o);
    ASSERT_TRUE(fuser.ok());
    fuser->add_exo(e);
    const FusedFrame f = fuser->fuse(e.host_ns, flat);
    const core::Vec3 middle = f.fingertips[2] - f.wrist;
    if (w == WristSource::glove) {
      EXPECT_NEAR(middle.z, -s.arm.hand_m, 1e-9);  // glove wrist angles 0: the hand hangs straight
    } else {
      EXPECT_NEAR(middle.x, -s.arm.hand_m, 2e-3);  // flexed toward the palm (−X for a right hand)
    }
  }
}

TEST(Fuser, SamplesThatDoNotFitTheSubjectAreCountedAndDropped) {
  const core::Subject s = subject("S01.toml");
  auto fuser = Fuser::create(s);
  ASSERT_TRUE(fuser.ok());
  core::GloveSample g;
  g.sensors = 18;
  fuser->add_glove(g);
  core::ExoSample e;
  e.channels = 5;
  fuser->add_exo(e);
  std::vector<FusedFrame> out;
  EXPECT_EQ(fuser->flush(out), 0u);
  EXPECT_EQ(fuser->stats().rejected_glove, 1u);
  EXPECT_EQ(fuser->stats().rejected_exo, 1u);
}

}  // namespace
}  // namespace graspd::fusion
