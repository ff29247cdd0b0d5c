// candump logs: parse/format round trips (standard, extended, empty), malformed lines named by number, the
// replay transport (fast, timed, gone at end), the writer and the recording decorator.
#include "drivers/transport/candump.hpp"
#include "tests/support/read_text.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace graspd::drivers::transport {
namespace {

using graspd::testing::read_text;
constexpr core::Nanos kMs = core::kNsPerMs;

std::string fixture(const std::string& name) { return std::string(GRASPD_SOURCE_DIR) + "/tests/unit/transport/data/" + name; }

Sleeper advance(core::FakeClock& clock) {
  return [&clock](core::Nanos ns) { clock.advance(ns); };
}

TEST(Candump, ParsesTheProtocolPageExample) {
  auto e = parse_candump_line("(1700000000.123456) can0 301#0A0B0C0D0E0F1011", 1);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->time_ns, 1'700'000'000'123'456'000);
  EXPECT_EQ(e->frame.host_ns, e->time_ns);
  EXPECT_EQ(e->interface, "can0");
  EXPECT_EQ(e->frame.id, 0x301u);
  EXPECT_FALSE(e->frame.extended);
  EXPECT_EQ(e->frame.dlc, 8);
  EXPECT_EQ(e->frame.data[0], 0x0A);
  EXPECT_EQ(e->frame.data[7], 0x11);
}

TEST(Candump, ParsesExtendedAndEmptyFrames) {
  auto ext = parse_candump_line("(1.000001) vcan1 18FF0001#0102", 4);
  ASSERT_TRUE(ext) << ext.error().message;
  EXPECT_TRUE(ext->frame.extended);
  EXPECT_EQ(ext->frame.id, 0x18FF0001u);
  EXPECT_EQ(ext->frame.dlc, 2);
  EXPECT_EQ(ext->line, 4);
  auto empty = parse_candump_line("(2.000000) can0 303#", 1);
  ASSERT_TRUE(empty) << empty.error().message;
  EXPECT_EQ(empty->frame.dlc, 0);
}

TEST(Candump, FixtureRoundTripsThroughFormat) {
  const std::string text = read_text(fixture("gypsy_can.log"));
  auto entries = parse_candump(text);
  ASSERT_TRUE(entries) << entries.error().message;
  ASSERT_EQ(entries->size(), 6u);
  std::string again;
  for (const auto& e : *entries) again += format_candump_line(e) + "\n";
  EXPECT_EQ(again, text);
}

TEST(Candump, RejectsMalformedLinesWithTheirNumber) {
  struct Case {
    const char* line;
    const char* fragment;
  };
  for (const Case& k : {Case{"(1.5) can0 301#00", "bad timestamp"},
                        Case{"1700000000.123456 can0 301#00", "bad timestamp"},
                        Case{"(1.000000) can0 3010#00", "3 (standard) or 8 (extended)"},
                        Case{"(1.000000) can0 800#00", "exceeds 7FF"},
                        Case{"(1.000000) can0 3G1#00", "not hex"},
                        Case{"(1.000000) can0 301#0", "odd number"},
                        Case{"(1.000000) can0 301#000102030405060708", "more than 8"},
                        Case{"(1.000000) can0 301#R", "remote (RTR) frames are not supported"},
                        Case{"(1.000000) can0 301##1", "CAN FD"},
                        Case{"(1.000000) can0 30100", "has no '#'"},
                        Case{"(1.000000) can0 301 00", "want '(SECONDS.MICROS)"},
                        Case{"(1.000000) can0", "want '(SECONDS.MICROS) IFACE ID#DATA'"},
                        Case{"(1.000000) can0 301#zz", "bad hex in data byte 0"}}) {
    auto e = parse_candump_line(k.line, 7);
    ASSERT_FALSE(e) << k.line;
    EXPECT_NE(e.error().message.find("line 7: "), std::string::npos) << e.error().message;
    EXPECT_NE(e.error().message.find(k.fragment), std::string::npos) << e.error().message;
  }
}

TEST(Candump, LoadNamesThePathAndLine) {
  auto entries = load_candump(fixture("bad_remote.log"));
  ASSERT_FALSE(entries);
  EXPECT_NE(entries.error().message.find("bad_remote.log: candump line 2: remote"), std::string::npos)
      << entries.error().message;
  EXPECT_FALSE(load_candump("/nonexistent/x.log"));
}

TEST(Candump, SkipsBlankAndCommentLines) {
  auto entries = parse_candump("\n# exo session 3\n(1.000000) can0 300#01\n\n");
  ASSERT_TRUE(entries) << entries.error().message;
  ASSERT_EQ(entries->size(), 1u);
  EXPECT_EQ((*entries)[0].line, 3);
}

TEST(CandumpReplay, FastReplaysEveryFrameThenGone) {
  core::FakeClock clock;
  auto replay = CandumpReplay::open_file(fixture("gypsy_can.log"), {}, clock, advance(clock));
  ASSERT_TRUE(replay) << replay.error().message;
  std::vector<std::uint32_t> ids;
  CanFrame f;
  IoResult r;
  while ((r = (*replay)->read_frame(f, 0)).status == IoStatus::ok) ids.push_back(f.id);
  EXPECT_EQ(r.status, IoStatus::gone);
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x300, 0x301, 0x302, 0x300, 0x18FF0001, 0x303}));
  EXPECT_EQ(clock.now_ns(), 0);
}

TEST(CandumpReplay, TimedFollowsTheLogDeltas) {
  core::FakeClock clock(1000);
  auto entries = parse_candump(read_text(fixture("gypsy_can.log")));
  ASSERT_TRUE(entries);
  ReplayOptions opt;
  opt.pacing = ReplayPacing::timed;
  CandumpReplay replay(entries.value(), "can", opt, clock, advance(clock));
  CanFrame f;
  ASSERT_EQ(replay.read_frame(f, 0).status, IoStatus::ok);  // first frame due at once
  EXPECT_EQ(f.host_ns, 1'700'000'000'100'000'000);
  ASSERT_EQ(replay.read_frame(f, kMs).status, IoStatus::ok);
  ASSERT_EQ(replay.read_frame(f, kMs).status, IoStatus::ok);
  EXPECT_EQ(replay.read_frame(f, kMs).status, IoStatus::timeout);  // next group 8.333 ms later
  ASSERT_EQ(replay.read_frame(f, 20 * kMs).status, IoStatus::ok);
  EXPECT_EQ(clock.now_ns(), 1000 + 8'333 * core::kNsPerUs);
  EXPECT_EQ(f.id, 0x300u);
  EXPECT_EQ(f.data[0], 0x2B);
}

TEST(CandumpReplay, RecordsWrites) {
  core::FakeClock clock(42);
  CandumpReplay replay({}, "can", {}, clock, advance(clock));
  CanFrame f;
  f.id = 0x310;
  f.dlc = 1;
  f.data[0] = 0x55;
  EXPECT_EQ(replay.write_frame(f).status, IoStatus::ok);
  ASSERT_EQ(replay.writes().size(), 1u);
  EXPECT_EQ(replay.writes()[0].id, 0x310u);
  EXPECT_EQ(replay.writes()[0].host_ns, 42);
  CanFrame in;
  EXPECT_EQ(replay.read_frame(in, 0).status, IoStatus::gone);  // an empty log is gone at once
}

TEST(CandumpWriter, RecordingTransportLogsReadFramesThatReplayBackIdentically) {
  core::FakeClock clock;
  auto source = parse_candump(read_text(fixture("gypsy_can.log")));
  ASSERT_TRUE(source);
  CandumpReplay replay(source.value(), "can0", {}, clock, advance(clock));
  const std::string path = ::testing::TempDir() + "/recorded_can.log";
  auto writer = CandumpWriter::open(path, "can0");
  ASSERT_TRUE(writer) << writer.error().message;
  CandumpRecordingTransport rec(replay, **writer);
  EXPECT_EQ(rec.name(), "can0");
  CanFrame f;
  while (rec.read_frame(f, 0).status == IoStatus::ok) {
  }
  EXPECT_TRUE(rec.log_status());
  EXPECT_EQ((*writer)->frames_written(), 6u);
  EXPECT_EQ(read_text(path), read_text(fixture("gypsy_can.log")));
}

TEST(CandumpWriter, AppliesTheTimeOffsetAndLogsWritesWhenAsked) {
  core::FakeClock clock(5 * core::kNsPerSec);
  CandumpReplay sink({}, "vcan0", {}, clock, advance(clock));
  const std::string path = ::testing::TempDir() + "/offset_can.log";
  auto writer = CandumpWriter::open(path, "vcan0", 1'700'000'000 * core::kNsPerSec);
  ASSERT_TRUE(writer);
  CandumpRecordingTransport rec(sink, **writer, /*log_writes=*/true, clock);
  CanFrame f;
  f.id = 0x1ABCDEF;
  f.extended = true;
  f.dlc = 3;
  f.data = {1, 2, 3};
  ASSERT_EQ(rec.write_frame(f).status, IoStatus::ok);
  EXPECT_EQ(read_text(path), "(1700000005.000000) vcan0 01ABCDEF#010203\n");
}

TEST(CandumpWriter, OpenErrorNamesThePath) {
  auto w = CandumpWriter::open("/nonexistent-dir/can.log", "can0");
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("/nonexistent-dir/can.log"), std::string::npos);
}

}  // namespace
}  // namespace graspd::drivers::transport
