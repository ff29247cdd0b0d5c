// Offline device streams: the codecs decode exactly what the simulator meant, and the Fuser recovers the ground
// truth from them under drift and jitter (the fast twin of tests/e2e/sim, without ptys or real time).
#include "drivers/sim/offline.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drivers/sim/subject_gen.hpp"
#include "fusion/fuser.hpp"

namespace graspd::drivers::sim {
namespace {

TEST(SimulatedSubject, IsValidDeterministicAndVariesBetweenSubjects) {
  auto a = make_simulated_subject(0, 9), b = make_simulated_subject(0, 9), c = make_simulated_subject(1, 9);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(a->subject.id, "P01");
  EXPECT_EQ(c->subject.id, "P02");
  EXPECT_EQ(core::format_subject(a->subject), core::format_subject(b->subject));
  EXPECT_NE(a->subject.arm.upper_arm_m, c->subject.arm.upper_arm_m);
  EXPECT_NE(a->style.reach_s, c->style.reach_s);
  // The file it would write reads back to the same subject.
  auto back = core::parse_subject(core::format_subject(a->subject), "P01.toml");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(core::format_subject(*back), core::format_subject(a->subject));
  // Every protocol angle is in reach for several subjects.
  for (int i = 0; i < 6; ++i) {
    auto s = make_simulated_subject(i, 1234);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto seq = TrialSequence::create(s->subject, s->style, protocol_trials(s->object, 1, 1), false);
    EXPECT_TRUE(seq.ok()) << (seq.ok() ? "" : seq.error().message);
  }
}

struct OfflineRun {
  SimulatedSubject sim;
  TrialSequence seq;
  OfflineStreams streams;
  DecodedSamples decoded;
};

OfflineRun make_run(const RigOptions& options, core::Nanos t0) {
  auto sim = make_simulated_subject(2, 77);
  EXPECT_TRUE(sim.ok());
  auto seq = TrialSequence::create(sim->subject, sim->style, protocol_trials(sim->object, 1, 3), false);
  EXPECT_TRUE(seq.ok());
  OfflineStreams streams = make_offline_streams(*seq, options, t0, seq->pass_duration_ns());
  DecodedSamples decoded = decode_offline(streams);
  return {std::move(*sim), std::move(*seq), std::move(streams), std::move(decoded)};
}

TEST(OfflineStreams, DecodeToTheValuesTheSubjectProduced) {
  RigOptions options;
  const OfflineRun run = make_run(options, 5 * core::kNsPerSec);
  EXPECT_EQ(run.decoded.glove_bad, 0u);
  EXPECT_EQ(run.decoded.exo_bad, 0u);
  ASSERT_EQ(run.decoded.glove.size(), run.streams.glove.size());
  ASSERT_EQ(run.decoded.exo.size(), run.streams.exo.size());
  // ~100 Hz glove and ~120 Hz exoskeleton over the pass.
  const double seconds = static_cast<double>(run.seq.pass_duration_ns()) / 1e9;
  EXPECT_NEAR(static_cast<double>(run.decoded.glove.size()) / seconds, 100.0, 1.0);
  EXPECT_NEAR(static_cast<double>(run.decoded.exo.size()) / seconds, 120.0, 1.0);
  for (std::size_t i = 0; i < run.decoded.glove.size(); i += 97) {
    const core::GloveSample& g = run.decoded.glove[i];
    ASSERT_TRUE(g.device_ns.has_value());
    const auto want = glove_values_at(run.seq, options.glove_clock, static_cast<core::Nanos>(i + 1) * 10 * core::kNsPerMs);
    for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(g.raw[k], want[k]) << i << " " << k;
  }
  const core::ExoSample& x = run.decoded.exo[300];
  const auto want = exo_counts(run.seq.subject().exo,
                               run.seq.at(options.exo_clock.true_ns(x.device_ns)).truth.arm);
  for (std::size_t c = 0; c < want.size(); ++c) EXPECT_EQ(x.raw[c], want[c]);
}

TEST(OfflineStreams, FuserRecoversGroundTruthUnderDriftAndJitter) {
  RigOptions options;  // glove −200 ppm, exo +200 ppm, ±2 ms
  const core::Nanos t0 = 100 * core::kNsPerSec;
  const OfflineRun run = make_run(options, t0);
  fusion::FuserOptions fo;
  fo.max_delay_ns = 40 * core::kNsPerMs;
  auto fuser = fusion::Fuser::create(run.seq.subject(), fo);
  ASSERT_TRUE(fuser.ok());
  std::vector<fusion::FusedFrame> frames;
  std::size_t gi = 0, ei = 0;
  const auto& g = run.decoded.glove;
  const auto& e = run.decoded.exo;
  while (gi < g.size() || ei < e.size()) {
    const bool glove_next = ei >= e.size() || (gi < g.size() && g[gi].host_ns < e[ei].host_ns);
    const core::Nanos now = glove_next ? g[gi].host_ns : e[ei].host_ns;
    if (glove_next) fuser->add_glove(g[gi++]);
    else fuser->add_exo(e[ei++]);
    fuser->poll(now, frames);
  }
  fuser->flush(frames);
  ASSERT_EQ(frames.size(), g.size());
  double wrist = 0.0, cf = 0.0, dt = 0.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const core::Nanos sampled = options.glove_clock.true_ns(*g[i].device_ns);
    if (sampled < 2 * core::kNsPerSec) continue;  // the clock fits settle
    ASSERT_FALSE(frames[i].stale);
    const GroundTruth truth = run.seq.at(sampled).truth;
    wrist = std::max(wrist, core::distance(frames[i].wrist, truth.pose.wrist));
    cf = std::max(cf, std::fabs(frames[i].cf - truth.cf));
    dt = std::max(dt, std::fabs(static_cast<double>(frames[i].t_ns - (t0 + sampled))));
  }
  std::printf("offline: wrist max %.2f mm, cf max %.4f, time max %.3f ms\n", wrist * 1e3, cf, dt / 1e6);
  EXPECT_LE(wrist, 5e-3);
  EXPECT_LE(cf, 0.02);
  EXPECT_LE(dt, 1e6);
}

}  // namespace
}  // namespace graspd::drivers::sim
