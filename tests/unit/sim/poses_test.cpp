// Calibration poses held on request: what each pose puts on the devices, the switch, and the stdin line parser.
#include "drivers/sim/pose_input.hpp"
#include "drivers/sim/poses.hpp"
#include "drivers/sim/sources.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <vector>

#include "core/time.hpp"

namespace graspd::drivers::sim {
namespace {

TrialSequence sequence() {
  auto s = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  EXPECT_TRUE(s.ok());
  auto seq = TrialSequence::create(*s, {}, protocol_trials(GraspObject{}, 1, 3), false);
  EXPECT_TRUE(seq.ok()) << (seq.ok() ? "" : seq.error().message);
  return std::move(*seq);
}

std::vector<std::uint16_t> rounded(const std::vector<double>& v) {
  std::vector<std::uint16_t> out;
  for (double x : v) out.push_back(static_cast<std::uint16_t>(std::lround(x)));
  return out;
}

TEST(HeldPoses, PutTheSubjectsCalibrationValuesOnBothDevices) {
  const TrialSequence seq = sequence();
  const core::Subject& s = seq.subject();
  PoseSwitch poses(PoseSwitch::State{HeldPose::null_pose, 0});
  SessionExoSource exo(seq, DeviceClockModel{150.0}, false, &poses);
  gypsy::SourceFrame f;
  ASSERT_TRUE(exo.next(0, 5 * core::kNsPerSec, f));
  for (std::size_t c = 0; c < s.exo.channels(); ++c) EXPECT_EQ(f.channels[c], std::lround(s.exo.offset[c])) << c;
  const DeviceClockModel glove_clock{-150.0};
  poses.set(HeldPose::flat, 0);
  EXPECT_EQ(glove_values_at(seq, glove_clock, 2 * core::kNsPerSec, &poses), rounded(s.glove.flat_raw));
  poses.set(HeldPose::fist, 0);
  EXPECT_EQ(glove_values_at(seq, glove_clock, 2 * core::kNsPerSec, &poses), rounded(s.glove.fist_raw));
  ASSERT_TRUE(exo.next(1, 5 * core::kNsPerSec, f));
  EXPECT_NE(f.channels[3], std::lround(s.exo.offset[3])) << "flat and fist: the arm at rest, elbow bent";
}

TEST(HeldPoses, ReachPlaysTheTrialsFromTheSwitch) {
  const TrialSequence seq = sequence();
  const core::Nanos since = 3 * core::kNsPerSec, t = seq.trials()[0].reach_end_ns();
  const PoseSample p = pose_sample(seq, HeldPose::reach, since, since + t);
  EXPECT_EQ(p.glove_raw, seq.at(t).truth.glove_raw);
  EXPECT_EQ(p.arm.rad, seq.at(t).truth.arm.rad);
  // Without a switch the trials play from session time 0, as before.
  EXPECT_EQ(glove_values_at(seq, DeviceClockModel{}, t), glove_counts(seq.at(t).truth.glove_raw, 22));
}

TEST(PoseLines, ParseWordsSkipCommentsAndNameTheBadLine) {
  std::vector<HeldPose> got;
  std::vector<std::string> errors;
  PoseLineParser p([&](HeldPose h) { got.push_back(h); }, [&](const std::string& e) { errors.push_back(e); });
  p.feed("null\n  flat \r\n# a comment\n\nfi");
  p.feed("st\nwave\nreach");
  p.finish();
  EXPECT_EQ(got, (std::vector<HeldPose>{HeldPose::null_pose, HeldPose::flat, HeldPose::fist, HeldPose::reach}));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "line 6: unknown pose 'wave' (expected null, flat, fist or reach)");
}

TEST(PoseLines, TheReaderThreadDeliversEachLineAndStopsAtEndOfInput) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::atomic<int> fists{0};
  PoseInputThread reader(fds[0], [&](HeldPose h) { fists += h == HeldPose::fist ? 1 : 0; }, [](const std::string&) {});
  ASSERT_EQ(::write(fds[1], "fist\nfist\n", 10), 10);
  ::close(fds[1]);
  const core::Nanos end = core::monotonic_now_ns() + 5 * core::kNsPerSec;
  while (!reader.finished() && core::monotonic_now_ns() < end) ::usleep(1000);
  EXPECT_TRUE(reader.finished());
  EXPECT_EQ(fists.load(), 2);
  ::close(fds[0]);
}

}  // namespace
}  // namespace graspd::drivers::sim
