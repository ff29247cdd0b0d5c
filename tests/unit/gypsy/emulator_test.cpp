// Tests of the Gypsy emulator: frame generation from channel sources, pacing on a FakeClock, and that the serial
// and CAN outputs decode back to the same frames.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/gypsy/emulator.hpp"
#include "drivers/transport/fake.hpp"

namespace graspd::drivers::gypsy {
namespace {

// A source that counts: channel i of frame k = (k + i) % 4096; ends after `frames`.
class CountingSource final : public ChannelSource {
 public:
  explicit CountingSource(std::int64_t frames) : frames_(frames) {}
  bool next(std::int64_t index, core::Nanos, SourceFrame& out) override {
    if (index >= frames_) return false;
    for (int i = 0; i < kMaxChannels; ++i) out.channels[i] = static_cast<std::uint16_t>((index + i) % 4096);
    out.contacts = static_cast<std::uint8_t>(index & 0x0F);
    out.gyro_centi_dps = std::array<std::int16_t, 3>{static_cast<std::int16_t>(-index), 1, 2};
    return true;
  }

 private:
  std::int64_t frames_;
};

TEST(GypsyFrameGenerator, CountersStartWhereToldAndWrap) {
  CountingSource src(4);
  EmulatorConfig cfg;
  cfg.channels = 7;
  cfg.first_counter = 65534;
  FrameGenerator gen(cfg, src);
  std::vector<std::uint16_t> counters;
  while (auto f = gen.next()) counters.push_back(f->counter);
  EXPECT_EQ(counters, (std::vector<std::uint16_t>{65534, 65535, 0, 1}));
}

TEST(GypsyFrameGenerator, FrameTimesAreExactMultiplesOfThePeriod) {
  CountingSource src(1);
  EmulatorConfig cfg;
  FrameGenerator gen(cfg, src);
  EXPECT_EQ(gen.time_of(120), core::kNsPerSec);
  EXPECT_EQ(gen.time_of(1), 8'333'333);
}

TEST(GypsyFrameGenerator, GyroBlockOnlyWhenConfigured) {
  CountingSource src(2);
  EmulatorConfig cfg;
  cfg.channels = 3;
  cfg.gyro = true;
  FrameGenerator gen(cfg, src);
  gen.next();
  const Frame f = *gen.next();
  EXPECT_TRUE(f.gyro_present);
  EXPECT_EQ(f.flags, kFlagGyro | 0x01);
  EXPECT_EQ(f.gyro_centi_dps[0], -1);
}

TEST(GypsyEmulator, SerialAndCanOutputsDecodeToTheSameFrames) {
  core::FakeClock clock;
  transport::FakeByteTransport port(clock, "pty:/dev/pts/99");
  std::vector<transport::CanFrame> can;
  CountingSource src(25);
  EmulatorConfig cfg;
  cfg.channels = 18;
  FrameGenerator gen(cfg, src);
  EmulatorSinks sinks{&port, [&](const transport::CanFrame& f) { can.push_back(f); return core::ok_status(); }};
  RunOptions opt;
  opt.realtime = false;
  opt.host_base_ns = 5 * core::kNsPerSec;
  const RunStats stats = run_emulator(gen, sinks, opt, clock, [&](core::Nanos ns) { clock.advance(ns); });
  EXPECT_EQ(stats.frames, 25u);

  SerialDecoder dec;
  std::vector<Frame> serial;
  dec.feed(port.written_bytes(), [&](const Frame& f, std::uint32_t) { serial.push_back(f); });
  CanReassembler reasm(CanConfig{kDefaultCanBaseId, 18});
  std::vector<Frame> from_can;
  for (const auto& cf : can) {
    CanRecord r{cf.id, cf.extended, cf.dlc, cf.data};
    Frame f;
    if (reasm.feed(r, f).frame) from_can.push_back(f);
  }
  ASSERT_EQ(serial.size(), 25u);
  ASSERT_EQ(from_can.size(), 25u);
  for (std::size_t k = 0; k < 25; ++k) {
    EXPECT_EQ(serial[k], from_can[k]) << k;
    EXPECT_EQ(serial[k].channels[17], (k + 17) % 4096);
  }
  EXPECT_EQ(dec.stats().discarded_bytes, 0u);
  ASSERT_EQ(can.size(), 25u * 6);
  EXPECT_EQ(can[0].host_ns, 5 * core::kNsPerSec);
  EXPECT_EQ(can[6].host_ns, 5 * core::kNsPerSec + 8'333'333);
  EXPECT_EQ(can[1].host_ns - can[0].host_ns, cfg.can_frame_spacing_ns);
}

TEST(GypsyEmulator, RealtimeRunPacesFramesAtTheRateAndStopsAfterTheDuration) {
  core::FakeClock clock(42 * core::kNsPerSec);
  transport::FakeByteTransport port(clock, "pty:/dev/pts/99");
  ArmMotionSource src;
  EmulatorConfig cfg;
  FrameGenerator gen(cfg, src);
  RunOptions opt;
  opt.duration_ns = core::kNsPerSec;
  const RunStats stats =
      run_emulator(gen, {&port, {}}, opt, clock, [&](core::Nanos ns) { clock.advance(ns); });
  EXPECT_EQ(stats.frames, 120u);
  EXPECT_EQ(port.writes().size(), 120u);
  EXPECT_GE(clock.now_ns(), 42 * core::kNsPerSec + gen.time_of(119));
  EXPECT_LT(clock.now_ns(), 42 * core::kNsPerSec + core::kNsPerSec);
}

TEST(GypsyEmulator, AStopRequestEndsTheRun) {
  core::FakeClock clock;
  transport::FakeByteTransport port(clock);
  ArmMotionSource src;
  FrameGenerator gen({}, src);
  std::atomic<bool> stop{false};
  int sleeps = 0;
  const RunStats stats = run_emulator(gen, {&port, {}}, {}, clock, [&](core::Nanos ns) {
    clock.advance(ns);
    if (++sleeps == 10) stop = true;
  }, &stop);
  EXPECT_GT(stats.frames, 0u);
  EXPECT_LT(stats.frames, 20u);
}

TEST(GypsyArmMotion, StartsInTheNullPoseAndReachesAtHalfCycle) {
  ArmMotionSource src(4 * core::kNsPerSec);
  SourceFrame f;
  ASSERT_TRUE(src.next(0, 0, f));
  for (int i = 0; i < 18; ++i) EXPECT_EQ(f.channels[i], 2048) << i;
  ASSERT_TRUE(src.next(240, 2 * core::kNsPerSec, f));
  EXPECT_EQ(f.channels[0], raw_from_deg(70.0));  // shoulder flexion at its peak
  EXPECT_EQ(f.channels[3], raw_from_deg(60.0));  // elbow
  EXPECT_EQ(f.channels[7], 2048);
  EXPECT_EQ(f.contacts, 0x0F);
}

TEST(GypsyArmMotion, RawFromDegreesUsesTheDefaultCalibrationAndClamps) {
  EXPECT_EQ(raw_from_deg(0.0), 2048);
  EXPECT_EQ(raw_from_deg(8.8), 2148);
  EXPECT_EQ(raw_from_deg(1000.0), 4095);
  EXPECT_EQ(raw_from_deg(-1000.0), 0);
}

TEST(GypsyJsonLinesSource, ParsesArraysAndObjects) {
  auto a = parse_channel_line("[1, 2, 3]", 3, "m:1");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->channels[2], 3);
  auto o = parse_channel_line(R"({"channels":[4095,0,7],"contacts":5,"gyro":[-1,2,-3]})", 3, "m:2");
  ASSERT_TRUE(o.ok()) << o.error().message;
  EXPECT_EQ(o->contacts, 5);
  EXPECT_EQ((*o->gyro_centi_dps)[2], -3);
}

TEST(GypsyJsonLinesSource, ErrorsNameTheLineAndTheProblem) {
  const auto count = parse_channel_line("[1, 2]", 3, "m.jsonl:7");
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.error().message.find("m.jsonl:7"), std::string::npos);
  EXPECT_NE(count.error().message.find("expected 3"), std::string::npos);
  const auto range = parse_channel_line("[1, 4096, 3]", 3, "m.jsonl:8");
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find("channel 1"), std::string::npos);
  EXPECT_FALSE(parse_channel_line("[1, 2", 3, "x").ok());
}

TEST(GypsyJsonLinesSource, PlaysTheFileOnceOrLoops) {
  const std::string path = std::string(GRASPD_BINARY_DIR) + "/gypsy_motion_test.jsonl";
  {
    std::ofstream out(path);
    out << "[10, 20]\n\n[30, 40]\n";
  }
  auto once = JsonLinesSource::load(path, 2, false);
  ASSERT_TRUE(once.ok()) << once.error().message;
  SourceFrame f;
  EXPECT_TRUE(once.value()->next(1, 0, f));
  EXPECT_EQ(f.channels[1], 40);
  EXPECT_FALSE(once.value()->next(2, 0, f));
  auto loop = JsonLinesSource::load(path, 2, true);
  ASSERT_TRUE(loop.ok());
  EXPECT_TRUE(loop.value()->next(2, 0, f));
  EXPECT_EQ(f.channels[0], 10);
  const auto bad = JsonLinesSource::load(path, 3, false);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find(path + ":1"), std::string::npos);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace graspd::drivers::gypsy
