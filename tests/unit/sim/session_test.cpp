// Session timeline, device clock models and the emulator sources fed by the simulated subject.
#include "drivers/sim/session.hpp"

#include <gtest/gtest.h>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/sim/sources.hpp"
#include "drivers/sim/subject_gen.hpp"
#include "tests/support/fixture_subject.hpp"

namespace graspd::drivers::sim {
namespace {

using graspd::testing::load_fixture_subject;

TrialSequence make_sequence(const core::Subject& s, bool loop) {
  auto seq = TrialSequence::create(s, {}, protocol_trials(GraspObject{}, 1, 5), loop);
  EXPECT_TRUE(seq.ok()) << (seq.ok() ? "" : seq.error().message);
  return std::move(*seq);
}

TEST(DeviceClockModel, RunsFastByItsDriftAndInvertsExactly) {
  const DeviceClockModel fast{200.0}, slow{-200.0};
  EXPECT_EQ(fast.device_ns(core::kNsPerSec), core::kNsPerSec + 200'000);
  EXPECT_EQ(slow.device_ns(core::kNsPerSec), core::kNsPerSec - 200'000);
  for (core::Nanos t : {core::Nanos{0}, core::Nanos{123'456'789}, 3600 * core::kNsPerSec}) {
    EXPECT_LE(std::llabs(fast.true_ns(fast.device_ns(t)) - t), 1);
  }
}

TEST(ProtocolTrials, FourAnglesTimesAttemptsEachWithItsOwnSeed) {
  const std::vector<TrialSpec> specs = protocol_trials(GraspObject{}, 10, 3);
  ASSERT_EQ(specs.size(), 40u);
  EXPECT_EQ(specs[0].angle_deg, 0);
  EXPECT_EQ(specs[10].angle_deg, 30);
  EXPECT_EQ(specs[20].angle_deg, 60);
  EXPECT_EQ(specs[39].angle_deg, 90);
  EXPECT_EQ(specs[39].attempt, 9);
  EXPECT_NE(specs[0].seed, specs[1].seed);
  EXPECT_EQ(protocol_trials(GraspObject{}, 10, 3)[7].seed, specs[7].seed);
}

TEST(DefaultObjects, TheHandleCarriesTheStudysGraspMarginAndTheBoxesNone) {
  const std::vector<core::Vec3> sizes = default_object_sizes();
  ASSERT_EQ(sizes.size(), 3u);
  EXPECT_EQ(default_grasp_margin_m(sizes[0]), 0.10);  // the 2.5 cm handle (matcher/PARAMETERS.md)
  EXPECT_EQ(default_grasp_margin_m(sizes[1]), 0.0);
  EXPECT_EQ(default_grasp_margin_m(sizes[2]), 0.0);
  const core::Subject s = load_fixture_subject("S01.toml");
  EXPECT_EQ(object_for(s).margin_m, 0.0);
  EXPECT_EQ(object_for(s, sizes[0]).margin_m, 0.10);
  EXPECT_EQ(protocol_trials(object_for(s, sizes[0]), 1, 1).back().object.margin_m, 0.10);
}

TEST(TrialSequence, PlaysTrialsBackToBackAndLoopsWhenAsked) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const TrialSequence once = make_sequence(s, false), looped = make_sequence(s, true);
  ASSERT_EQ(once.trials().size(), 4u);
  const core::Nanos second = once.trial_start_ns(1);
  EXPECT_EQ(second, once.trials()[0].duration_ns());
  const SessionSample a = once.at(second + 700 * core::kNsPerMs);
  EXPECT_EQ(a.trial, 1u);
  EXPECT_EQ(a.truth.arm.rad, once.trials()[1].at(700 * core::kNsPerMs).arm.rad);
  const core::Nanos pass = once.pass_duration_ns();
  const SessionSample b = looped.at(pass + second + 700 * core::kNsPerMs);
  EXPECT_EQ(b.trial, 1u);
  EXPECT_EQ(b.trial_start_ns, pass + second);
  EXPECT_EQ(b.truth.arm.rad, a.truth.arm.rad);
  const SessionSample end = once.at(pass + 5 * core::kNsPerSec);
  EXPECT_EQ(end.trial, 3u);
  EXPECT_EQ(end.truth.phase, Phase::rest_after);
}

TEST(SessionExoSource, SendsTheSubjectsArmThroughTheExoClock) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const TrialSequence seq = make_sequence(s, false);
  const DeviceClockModel clock{200.0};
  SessionExoSource src(seq, clock);
  gypsy::SourceFrame f;
  const core::Nanos device = 1'234'000'000;
  ASSERT_TRUE(src.next(0, device, f));
  const std::vector<std::uint16_t> want = exo_counts(s.exo, seq.at(clock.true_ns(device)).truth.arm);
  for (std::size_t c = 0; c < want.size(); ++c) EXPECT_EQ(f.channels[c], want[c]) << c;
  EXPECT_EQ(f.contacts, 0x0F);
  EXPECT_FALSE(src.next(1, clock.device_ns(seq.pass_duration_ns() + core::kNsPerSec), f)) << "one pass only";
}

TEST(ReplaceRecordValues, RewritesSensorValuesKeepingTimestampAndStatus) {
  cyberglove::RecordFormat format{22, true, true, false};
  cyberglove::RecordSpec spec;
  spec.raw.assign(22, 100);
  spec.ticks = 0x00123400;  // a zero byte: the timestamp escape must survive the rewrite
  spec.status = cyberglove::GloveStatus{true, false, false};
  std::vector<std::uint8_t> bytes;
  cyberglove::encode_record(bytes, format, spec);
  cyberglove::encode_record(bytes, format, spec);
  std::vector<std::uint16_t> values(22);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<std::uint16_t>(10 + i);
  values[3] = 0;  // clamped to 1: a 0 byte would end the record
  ASSERT_TRUE(replace_record_values(bytes, format, values));
  cyberglove::Decoder d(format);
  d.expect_records();
  std::span<const std::uint8_t> in(bytes);
  int records = 0;
  while (!in.empty()) {
    cyberglove::Event ev;
    in = in.subspan(d.next(in, ev));
    if (ev.kind != cyberglove::EventKind::record) continue;
    ++records;
    EXPECT_EQ(ev.record.raw[0], 10);
    EXPECT_EQ(ev.record.raw[3], 1);
    EXPECT_EQ(ev.record.raw[21], 31);
    EXPECT_EQ(ev.record.ticks, spec.ticks);
    ASSERT_TRUE(ev.record.status.has_value());
    EXPECT_TRUE(ev.record.status->plugged);
  }
  EXPECT_EQ(records, 2);
}

TEST(ReplaceRecordValues, LeavesAnythingButRecordsAlone) {
  std::vector<std::uint8_t> bytes;
  cyberglove::encode_echo(bytes, 'T');
  const std::vector<std::uint8_t> before = bytes;
  EXPECT_FALSE(replace_record_values(bytes, cyberglove::RecordFormat{}, std::vector<std::uint16_t>(22, 50)));
  EXPECT_EQ(bytes, before);
}

}  // namespace
}  // namespace graspd::drivers::sim
