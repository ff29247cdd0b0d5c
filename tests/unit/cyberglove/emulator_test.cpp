// CyberGlove emulator: exact reply bytes for the protocol table, streaming rules, Ctrl-C / Ctrl-R, es, hires.
#include <gtest/gtest.h>

#include <vector>

#include "drivers/cyberglove/emulator.hpp"
#include "tests/unit/cyberglove/decode_helpers.hpp"

namespace graspd::drivers::cyberglove {
namespace {

using Bytes = std::vector<std::uint8_t>;
using testing::decode_all;
using testing::records_only;

Bytes send(GloveEmulator& emu, Bytes cmd, core::Nanos now = 0) {
  Bytes out;
  emu.receive(cmd, now, out);
  return out;
}

TEST(CybergloveEmulator, AnswersEveryQueryWithTheTableBytes) {
  GloveEmulator emu(EmulatorConfig{});
  EXPECT_EQ(send(emu, {'?', 'G'}), (Bytes{0x3F, 0x47, 0x03, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'S'}), (Bytes{0x3F, 0x53, 0x16, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'N'}), (Bytes{0x3F, 0x4E, 0x16, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'R'}), (Bytes{0x3F, 0x52, 0x01, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'T'}), (Bytes{0x3F, 0x54, 0x04, 0x80, 0x00, 0x01, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'K'}), (Bytes{0x3F, 0x4B, 0x7F, 0xFF, 0x7F, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'M'}), (Bytes{0x3F, 0x4D, 0x7F, 0xFF, 0x7F, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'P'}), (Bytes{0x3F, 0x50, 0x00, 0xC0, 0x00, 0x00}));
  const Bytes info = send(emu, {'?', 'i'});
  ASSERT_GE(info.size(), 5u);
  EXPECT_EQ(Bytes(info.begin(), info.begin() + 4), (Bytes{'?', 'i', 0x0D, 0x0A}));
  EXPECT_EQ(info.back(), 0x00);
  EXPECT_NE(std::string(info.begin(), info.end()).find("CyberGlove"), std::string::npos);
}

TEST(CybergloveEmulator, SetCommandsEchoAndAreHonoured) {
  EmulatorConfig cfg;
  cfg.sensors = 18;
  cfg.right_hand = false;
  GloveEmulator emu(cfg);
  EXPECT_EQ(send(emu, {'?', 'R'}), (Bytes{0x3F, 0x52, 0x00, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'K'}), (Bytes{0x3F, 0x4B, 0x3F, 0xBB, 0x7B, 0x00}));
  EXPECT_EQ(send(emu, command_period(11520, 1)), (Bytes{0x54, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'T'}), (Bytes{0x3F, 0x54, 0x2D, 0x00, 0x00, 0x01, 0x00}));
  EXPECT_EQ(send(emu, {'U', 1}), (Bytes{0x55, 0x00}));
  EXPECT_EQ(send(emu, {'D', 1}), (Bytes{0x44, 0x00}));
  EXPECT_EQ(send(emu, {'F', 0}), (Bytes{0x46, 0x00}));
  EXPECT_EQ(send(emu, {'L', 1}), (Bytes{0x4C, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'P'}), (Bytes{0x3F, 0x50, 0x00, 0xA4, 0x00, 0x00}));
  EXPECT_EQ(send(emu, {'N', 10}), (Bytes{0x4E, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'N'}), (Bytes{0x3F, 0x4E, 0x0A, 0x00}));
  EXPECT_EQ(send(emu, {'N', 30}), (Bytes{'e', 'n', 0x00}));
  EXPECT_EQ(send(emu, {'U', 7}), (Bytes{'e', 'n', 0x00}));
  EXPECT_EQ(send(emu, {'M', 0x0F, 0x00, 0x00}), (Bytes{0x4D, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'N'}), (Bytes{0x3F, 0x4E, 0x04, 0x00}));  // only four sensors enabled now
  const Bytes g = send(emu, {'G'});
  Decoder dec(RecordFormat{4, true, true, false});
  const auto recs = records_only(decode_all(dec, g));
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].record.kind, 'G');
  EXPECT_TRUE(recs[0].record.status->light);
}

TEST(CybergloveEmulator, UnknownCommandGetsEQuestion) {
  GloveEmulator emu(EmulatorConfig{});
  EXPECT_EQ(send(emu, {'Z'}), (Bytes{'e', '?', 0x00}));
  EXPECT_EQ(send(emu, {'?', 'Z'}), (Bytes{'e', '?', 0x00}));
  EXPECT_EQ(send(emu, {0x03}), (Bytes{0x03, 0x00}));
}

TEST(CybergloveEmulator, CommandsSplitAcrossReadsAreAssembled) {
  GloveEmulator emu(EmulatorConfig{});
  EXPECT_TRUE(send(emu, {'T', 0x04}).empty());
  EXPECT_TRUE(send(emu, {0x80, 0x00}).empty());
  EXPECT_EQ(send(emu, {0x01}), (Bytes{0x54, 0x00}));
}

TEST(CybergloveEmulator, StreamsAtThePeriodIgnoresCommandsAndStopsOnCtrlC) {
  GloveEmulator emu(EmulatorConfig{});
  send(emu, {'D', 1});
  EXPECT_TRUE(send(emu, {'S'}).empty());
  Bytes out;
  emu.advance(95 * core::kNsPerMs, out);  // 100 Hz: records at 10, 20, ..., 90 ms
  Decoder dec(RecordFormat{22, true, false, false});
  auto recs = records_only(decode_all(dec, out));
  ASSERT_EQ(recs.size(), 9u);
  EXPECT_EQ(recs[1].record.error, 0);
  EXPECT_EQ(*recs[1].record.ticks - *recs[0].record.ticks, 1152u);
  EXPECT_TRUE(send(emu, {'?', 'G'}, 96 * core::kNsPerMs).empty());  // ignored while streaming
  EXPECT_EQ(send(emu, {0x03}, 97 * core::kNsPerMs), (Bytes{0x03, 0x00}));
  out.clear();
  emu.advance(500 * core::kNsPerMs, out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(send(emu, {'?', 'G'}, 501 * core::kNsPerMs), (Bytes{0x3F, 0x47, 0x03, 0x00}));
}

TEST(CybergloveEmulator, PeriodShorterThanAScanGivesEsRecords) {
  GloveEmulator emu(EmulatorConfig{});
  send(emu, command_period(115, 1));  // ~1 ms, below 22 × 0.25 ms + wire time
  send(emu, {'S'});
  Bytes out;
  emu.advance(100 * core::kNsPerMs, out);
  Decoder dec(RecordFormat{22, false, false, false});
  const auto recs = records_only(decode_all(dec, out));
  ASSERT_FALSE(recs.empty());
  EXPECT_LE(recs.size(), static_cast<std::size_t>(100 * core::kNsPerMs / emu.min_period_ns()) + 1);
  for (const auto& r : recs) EXPECT_EQ(r.record.error, 's');
  EXPECT_EQ(dec.counters().discarded_bytes, 0u);
}

TEST(CybergloveEmulator, CtrlRRestartsAfterAboutOnePointSevenFiveSeconds) {
  GloveEmulator emu(EmulatorConfig{});
  send(emu, {'D', 1});
  EXPECT_TRUE(send(emu, {0x12}, 0).empty());
  EXPECT_TRUE(send(emu, {'?', 'G'}, 1).empty());  // input lost while rebooting
  Bytes out;
  emu.advance(kRestartNs - 1, out);
  EXPECT_TRUE(out.empty());
  emu.advance(kRestartNs, out);
  EXPECT_EQ(out, (Bytes{0x12, 0x0D, 0x0A, 0x00}));
  EXPECT_EQ(send(emu, {'?', 'P'}, kRestartNs + 1), (Bytes{0x3F, 0x50, 0x00, 0xC0, 0x00, 0x00}));  // D reset
}

TEST(CybergloveEmulator, UnpluggedGloveReportsEg) {
  EmulatorConfig cfg;
  cfg.plugged = false;
  GloveEmulator emu(cfg);
  EXPECT_EQ(send(emu, {'?', 'G'}), (Bytes{0x3F, 0x47, 0x01, 0x00}));
  Decoder dec(RecordFormat{22, false, false, false});
  const auto recs = records_only(decode_all(dec, send(emu, {'G'})));
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].record.error, 'g');
}

TEST(CybergloveEmulator, HiresStreamIsStartedByUsbCommands) {
  EmulatorConfig cfg;
  cfg.hires = true;
  GloveEmulator emu(cfg);
  EXPECT_EQ(send(emu, {'1', 'S'}), (Bytes{'e', '?', 0x00}));  // USB streaming not on yet
  EXPECT_EQ(send(emu, {'1', 'e', 'u'}), (Bytes{'1', 'e', 0x0D, 0x00}));
  EXPECT_EQ(send(emu, {'1', 'S'}), (Bytes{'1', 'S', 0x0D, 0x00}));
  Bytes out;
  for (core::Nanos t = 0; t <= core::kNsPerSec; t += 10 * core::kNsPerMs) emu.advance(t, out);
  Decoder dec(RecordFormat{22, false, false, true});
  const auto recs = records_only(decode_all(dec, out));
  EXPECT_EQ(recs.size(), 90u);  // 30 fps × 3
  EXPECT_EQ(dec.counters().discarded_bytes, 0u);
  EXPECT_EQ(std::string(recs.back().record.timecode.begin(), recs.back().record.timecode.end()), "00:00:01:00:0");
  for (const auto& r : recs) {
    for (auto v : r.record.values()) EXPECT_TRUE(v >= 1 && v <= 4094);
  }
}

TEST(CybergloveEmulator, MotionFramesAreSentInWireOrder) {
  EmulatorConfig cfg;
  cfg.sensors = 18;
  for (int f = 0; f < 3; ++f) {
    std::vector<std::uint16_t> row;
    for (int i = 0; i < 18; ++i) row.push_back(static_cast<std::uint16_t>(10 * f + i + 1));
    cfg.motion.push_back(row);
  }
  GloveEmulator emu(cfg);
  Decoder dec(RecordFormat{18, false, false, false});
  for (int f = 0; f < 4; ++f) {
    const auto recs = records_only(decode_all(dec, send(emu, {'G'})));
    ASSERT_EQ(recs.size(), 1u);
    EXPECT_EQ(recs[0].record.raw[0], 10 * (f % 3) + 1);
    EXPECT_EQ(recs[0].record.raw[17], 10 * (f % 3) + 18);
  }
}

}  // namespace
}  // namespace graspd::drivers::cyberglove
