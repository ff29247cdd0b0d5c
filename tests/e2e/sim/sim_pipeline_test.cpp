// The whole path over ptys against the simulated subject's ground truth: SimRig (CyberGlove emulator + Gypsy
// frames, ±200 ppm device clocks, ±2 ms arrival jitter) → the real cyberglove and gypsy drivers on the pty
// slaves → fusion's device clocks and Fuser → fused frames, each compared with the truth at the instant the glove
// sampled it: wrist position, convergence factor and time alignment.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <pthread.h>
#include <sched.h>
#include <thread>
#include <vector>

#include "core/subject.hpp"
#include "drivers/cyberglove/driver.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/sim/rig.hpp"
#include "fusion/fuser.hpp"
#include "tests/support/fixture_subject.hpp"
#include "tests/support/serial_opener.hpp"
#include "tests/support/sim_session.hpp"

namespace graspd {
namespace {

using core::Nanos;

using graspd::testing::load_fixture_subject;

// A brisk subject so that a few seconds hold one trial per angle (plus a first one while the clocks settle).
drivers::sim::TrialSequence brisk_session(const core::Subject& subject, const std::vector<int>& angles) {
  drivers::sim::SubjectStyle style;
  style.rest_s = 0.15;
  style.reach_s = 0.8;
  style.hold_s = 0.25;
  style.return_s = 0.8;
  auto seq = graspd::testing::one_trial_per_angle(subject, style, angles, 42, false);
  EXPECT_TRUE(seq.ok()) << (seq.ok() ? "" : seq.error().message);
  return std::move(*seq);
}

struct Captured {
  std::vector<core::GloveSample> glove;
  std::vector<core::ExoSample> exo;
  drivers::gypsy::Health exo_health;
  drivers::cyberglove::DriverHealth glove_health;
  std::string glove_error;
};

core::GloveSample to_core(const drivers::cyberglove::GloveSample& s) {
  core::GloveSample g;
  g.host_ns = s.host_ns;
  g.device_ns = s.device_ns;
  g.ticks = s.ticks;
  if (s.record.status) g.status = s.record.status_byte;
  g.sensors = s.record.count;
  std::copy_n(s.record.raw.begin(), std::min<std::size_t>(s.record.count, g.raw.size()), g.raw.begin());
  return g;
}

// The drivers' reader threads run as the daemon's would on a lab machine: real-time, so that arrival stamps are
// taken when the bytes arrive, not when a loaded host gets round to it (tests run as root; without the
// permission the threads stay ordinary and the figures printed below show the difference).
constexpr int kReaderPriority = 20;

// Runs the rig and both drivers for `motion_ns` of session time; returns every sample the drivers delivered.
Captured run_pipeline(drivers::sim::SimRig& rig, Nanos motion_ns) {
  Captured c;
  std::atomic<bool> stop_rig{false}, stop_readers{false};
  std::thread rig_thread([&] { (void)rig.run(stop_rig); });
  auto exo = drivers::gypsy::Driver::serial(rig.exo_path(), graspd::testing::serial_opener(rig.exo_path()));
  std::thread exo_thread([&] {
    drivers::sim::make_thread_realtime(kReaderPriority);
    while (!stop_readers.load()) exo->poll_once([&](const core::ExoSample& s) { c.exo.push_back(s); });
    c.exo_health = exo->health();
  });
  drivers::cyberglove::Driver glove(graspd::testing::serial_opener(rig.glove_path()), drivers::cyberglove::DriverConfig{});
  drivers::sim::make_thread_realtime(kReaderPriority);
  const core::Status started = glove.start();
  if (!started) c.glove_error = started.error().message;
  const Nanos end = rig.t0_ns() + motion_ns;
  while (started && core::monotonic_now_ns() < end) {
    auto s = glove.next_sample(50 * core::kNsPerMs);
    if (!s) {
      c.glove_error = s.error().message;
      break;
    }
    if (*s) c.glove.push_back(to_core(**s));
  }
  c.glove_health = glove.health();
  glove.stop();
  stop_readers.store(true);
  exo_thread.join();
  stop_rig.store(true);
  rig_thread.join();
  sched_param normal{};
  ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &normal);
  return c;
}

struct Fused {
  std::vector<fusion::FusedFrame> frames;
  double glove_slope = 0.0, exo_slope = 0.0;  // fitted host ns per device ns
};

// Feeds the samples to the Fuser in arrival order, as the daemon's pipeline would, polling at each arrival.
Fused fuse(const core::Subject& subject, const Captured& c) {
  fusion::FuserOptions options;
  options.max_delay_ns = 40 * core::kNsPerMs;  // wait for the arm so it is interpolated, not extrapolated
  auto fuser = fusion::Fuser::create(subject, options);
  EXPECT_TRUE(fuser.ok()) << (fuser.ok() ? "" : fuser.error().message);
  std::vector<fusion::FusedFrame> frames;
  fuser->fuse_recorded(c.glove, c.exo, frames);
  return {frames, fuser->glove_clock().slope(), fuser->exo_clock().slope()};
}

struct Errors {
  std::vector<double> wrist_m, cf, time_ns;
  static double max_of(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }
  static double rms_of(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
  }
};

// p99.5 − p0.5 of the judged glove samples' arrival delays (host arrival − true sampling instant): the emulated jitter's width plus
// whatever the host's scheduling added.
double arrival_spread_ns(const drivers::sim::SimRig& rig, const Captured& c, Nanos from_ns) {
  std::vector<double> delay;
  for (const auto& g : c.glove) {
    const Nanos sampled = rig.glove_sample_time(*g.device_ns);
    if (sampled >= from_ns) delay.push_back(static_cast<double>(g.host_ns - (rig.t0_ns() + sampled)));
  }
  if (delay.size() < 10) return 0.0;
  std::sort(delay.begin(), delay.end());
  const auto at = [&](double q) { return delay[static_cast<std::size_t>(q * static_cast<double>(delay.size() - 1))]; };
  return at(0.995) - at(0.005);
}

// The first trial lets the clock fits settle; every glove sample of the later ones is judged.
void expect_pipeline_matches_truth(const char* subject_file, const std::vector<int>& angles) {
  const core::Subject subject = load_fixture_subject(subject_file);
  drivers::sim::RigOptions options;  // ±200 ppm (glove −200, exo +200), ±2 ms jitter
  options.realtime_priority = 30;
  auto rig = drivers::sim::SimRig::open(brisk_session(subject, angles), options);
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  const drivers::sim::TrialSequence& seq = (*rig)->sequence();
  const Captured c = run_pipeline(**rig, seq.pass_duration_ns());
  ASSERT_TRUE(c.glove_error.empty()) << c.glove_error;
  ASSERT_GT(c.glove.size(), 500u);
  ASSERT_GT(c.exo.size(), 600u);
  EXPECT_EQ(c.exo_health.gaps, 0u);
  EXPECT_EQ(c.glove_health.bad_records, 0u);

  if (std::getenv("SIM_E2E_DUMP")) {
    for (const core::ExoSample& x : c.exo) {
      const Nanos sampled = (*rig)->options().exo_clock.true_ns(x.device_ns);
      std::fprintf(stderr, "exo %lld %lld\n", static_cast<long long>(sampled),
                   static_cast<long long>(x.host_ns - ((*rig)->t0_ns() + sampled)));
    }
  }
  const Fused fused = fuse(subject, c);
  const std::vector<fusion::FusedFrame>& frames = fused.frames;
  ASSERT_EQ(frames.size(), c.glove.size());
  Errors e;
  std::size_t stale = 0, judged = 0;
  const Nanos settle_ns = seq.trial_start_ns(1);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    // The Fuser emits one frame per glove sample, in glove order.
    const fusion::FusedFrame& f = frames[i];
    ASSERT_EQ(f.arrival_ns, c.glove[i].host_ns);
    const Nanos sampled = (*rig)->glove_sample_time(*c.glove[i].device_ns);
    if (std::getenv("SIM_E2E_DUMP")) {
      std::fprintf(stderr, "dump %lld %lld %lld\n", static_cast<long long>(sampled),
                   static_cast<long long>(f.t_ns - ((*rig)->t0_ns() + sampled)),
                   static_cast<long long>(c.glove[i].host_ns - ((*rig)->t0_ns() + sampled)));
    }
    if (sampled < settle_ns) continue;
    ++judged;
    if (f.stale) {
      ++stale;
      continue;
    }
    const drivers::sim::SessionSample truth = seq.at(sampled);
    e.wrist_m.push_back(core::distance(f.wrist, truth.truth.pose.wrist));
    e.cf.push_back(std::fabs(f.cf - truth.truth.cf));
    e.time_ns.push_back(std::fabs(static_cast<double>(f.t_ns - ((*rig)->t0_ns() + sampled))));
  }
  std::printf("%s: %zu frames judged (%zu stale), %zu glove / %zu exo samples\n"
              "  wrist error  max %.2f mm  rms %.2f mm\n  cf error     max %.4f  rms %.4f\n"
              "  time error   max %.3f ms  rms %.3f ms\n  fitted drift glove %+.0f ppm exo %+.0f ppm (emulated %+.0f, %+.0f)"
              "  real-time emulator: %s\n",
              subject_file, judged, stale, c.glove.size(), c.exo.size(), Errors::max_of(e.wrist_m) * 1e3,
              Errors::rms_of(e.wrist_m) * 1e3, Errors::max_of(e.cf), Errors::rms_of(e.cf),
              Errors::max_of(e.time_ns) / 1e6, Errors::rms_of(e.time_ns) / 1e6, (1.0 / fused.glove_slope - 1.0) * 1e6,
              (1.0 / fused.exo_slope - 1.0) * 1e6, (*rig)->options().glove_clock.drift_ppm,
              (*rig)->options().exo_clock.drift_ppm, (*rig)->stats().realtime ? "yes" : "no");
  EXPECT_EQ(stale, 0u);
  ASSERT_GT(judged, 400u);
  EXPECT_LE(Errors::max_of(e.wrist_m), 5e-3);
  EXPECT_LE(Errors::max_of(e.cf), 0.02);
  // The 1 ms alignment bound holds for the emulated ±jitter; late wake-ups of a loaded host add one-sided delay
  // no clock fit can remove. When the arrivals' spread shows more than 1 ms of it, the bound cannot be judged on
  // this machine: say so with the figures (the offline twin, OfflineStreams.*, judges the fit without the host).
  const double host_noise_ms = arrival_spread_ns(**rig, c, settle_ns) / 1e6 - 2.0 * static_cast<double>(options.jitter_ns) / 1e6;
  std::printf("  arrival spread beyond the emulated jitter: %.3f ms\n", host_noise_ms);
  if (host_noise_ms > 1.0) {
    GTEST_SKIP() << "host scheduling added " << host_noise_ms << " ms of arrival spread beyond the emulated ±"
                 << options.jitter_ns / 1e6 << " ms: the 1 ms time-alignment bound cannot be judged here (measured "
                 << Errors::max_of(e.time_ns) / 1e6 << " ms)";
  }
  EXPECT_LE(Errors::max_of(e.time_ns), 1e6);
}

TEST(SimPipeline, FusedFramesMatchGroundTruthWithDriftAndJitterRightArm22Sensors) {
  expect_pipeline_matches_truth("S01.toml", {0, 0, 30, 60, 90});
}

TEST(SimPipeline, FusedFramesMatchGroundTruthLeftArm18SensorsOnAnUpperBodySuit) {
  expect_pipeline_matches_truth("S02.toml", {0, 60, 90});
}

}  // namespace
}  // namespace graspd
