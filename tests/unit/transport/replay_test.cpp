// ReplayTransport: '<' chunks in order with capture times, split reads, timed pacing on a FakeClock, gone at end.
#include "drivers/transport/replay.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace graspd::drivers::transport {
namespace {

constexpr core::Nanos kMs = core::kNsPerMs;

Capture script() {
  auto cap = parse_capture(
      "# graspd-capture 1\n"
      "0.000000 > 03\n"
      "0.050000 < 03 00\n"
      "0.100000 > 3f 47\n"
      "0.200000 < 3f 47 11 13 00\n");
  EXPECT_TRUE(cap) << cap.error().message;
  return cap.value();
}

Sleeper advance(core::FakeClock& clock) {
  return [&clock](core::Nanos ns) { clock.advance(ns); };
}

TEST(ReplayTransport, FastDeliversDeviceChunksWithCaptureTimesThenGone) {
  core::FakeClock clock;
  ReplayOptions opt;
  opt.host_base_ns = 1'000 * kMs;
  ReplayTransport t(script(), "replay:test", opt, clock, advance(clock));
  std::uint8_t buf[16];
  auto r = t.read_some(buf, 0);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 2u);
  EXPECT_EQ(r.host_ns, 1'050 * kMs);
  r = t.read_some(buf, 0);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 5u);
  EXPECT_EQ(r.host_ns, 1'200 * kMs);
  EXPECT_EQ(buf[3], 0x13);
  EXPECT_TRUE(t.at_end());
  r = t.read_some(buf, 0);
  EXPECT_EQ(r.status, IoStatus::gone);
  EXPECT_NE(r.message.find("replay:test"), std::string::npos);
  EXPECT_EQ(clock.now_ns(), 0);  // fast: no waiting
}

TEST(ReplayTransport, SplitsAChunkAcrossSmallReadsButNeverJoinsTwo) {
  core::FakeClock clock;
  ReplayTransport t(script(), "r", {}, clock, advance(clock));
  std::uint8_t buf[3];
  std::vector<std::size_t> sizes;
  for (IoResult r = t.read_some(buf, 0); r.status == IoStatus::ok; r = t.read_some(buf, 0)) sizes.push_back(r.bytes);
  EXPECT_EQ(sizes, (std::vector<std::size_t>{2, 3, 2}));
}

TEST(ReplayTransport, TimedWaitsForEachChunkAndTimesOutWhenNotDue) {
  core::FakeClock clock(5 * core::kNsPerSec);
  ReplayOptions opt;
  opt.pacing = ReplayPacing::timed;
  ReplayTransport t(script(), "r", opt, clock, advance(clock));
  std::uint8_t buf[16];
  auto r = t.read_some(buf, 20 * kMs);  // first chunk due at +50 ms
  EXPECT_EQ(r.status, IoStatus::timeout);
  EXPECT_EQ(clock.now_ns(), 5 * core::kNsPerSec + 20 * kMs);
  r = t.read_some(buf, 100 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(clock.now_ns(), 5 * core::kNsPerSec + 50 * kMs);  // slept exactly until due
  r = t.read_some(buf, core::kNsPerSec);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(clock.now_ns(), 5 * core::kNsPerSec + 200 * kMs);
}

TEST(ReplayTransport, TimedHonoursSpeed) {
  core::FakeClock clock;
  ReplayOptions opt;
  opt.pacing = ReplayPacing::timed;
  opt.speed = 4.0;
  ReplayTransport t(script(), "r", opt, clock, advance(clock));
  std::uint8_t buf[16];
  ASSERT_EQ(t.read_some(buf, core::kNsPerSec).status, IoStatus::ok);
  ASSERT_EQ(t.read_some(buf, core::kNsPerSec).status, IoStatus::ok);
  EXPECT_EQ(clock.now_ns(), 50 * kMs);  // 200 ms / 4
}

TEST(ReplayTransport, RecordsWritesWithTimesSinceStart) {
  core::FakeClock clock(100);
  ReplayTransport t(script(), "r", {}, clock, advance(clock));
  const std::uint8_t a[] = {0x03};
  const std::uint8_t b[] = {0x3f, 0x47};
  ASSERT_EQ(t.write_all(a).status, IoStatus::ok);
  clock.advance(7 * kMs);
  ASSERT_EQ(t.write_all(b).bytes, 2u);
  ASSERT_EQ(t.writes().size(), 2u);
  EXPECT_EQ(t.writes()[1].t_ns, 7 * kMs);
  EXPECT_EQ(t.writes()[1].dir, Direction::to_device);
  EXPECT_EQ(t.written_bytes(), std::vector<std::uint8_t>({0x03, 0x3f, 0x47}));
}

TEST(ReplayTransport, DiscardInFastModeDropsUpToTheNextHostWrite) {
  core::FakeClock clock;
  ReplayTransport t(script(), "r", {}, clock, advance(clock));
  t.discard_input();
  std::uint8_t buf[16];
  auto r = t.read_some(buf, 0);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 5u);  // the reply after `> 3f 47` survived
}

TEST(ReplayTransport, OpensRawFilesAndNamesMissingOnes) {
  const std::string path = ::testing::TempDir() + "/replay_raw.bin";
  std::ofstream(path, std::ios::binary) << std::string("\x47\x00\x13", 3);
  core::FakeClock clock;
  auto t = ReplayTransport::open_file(path, {}, clock, advance(clock));
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ((*t)->name(), "replay:" + path);
  std::uint8_t buf[8];
  auto r = (*t)->read_some(buf, 0);
  ASSERT_EQ(r.bytes, 3u);
  EXPECT_EQ(buf[2], 0x13);
  EXPECT_EQ((*t)->read_some(buf, 0).status, IoStatus::gone);
  auto missing = ReplayTransport::open_file("/nonexistent/replay.cap");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/replay.cap"), std::string::npos);
}

TEST(ReplayTransport, GatedRepliesWaitForTheDriversCommands) {
  core::FakeClock clock;
  ReplayOptions opt;
  opt.gate_on_writes = true;
  ReplayTransport t(script(), "r", opt, clock, advance(clock));
  std::uint8_t buf[16];
  EXPECT_EQ(t.read_some(buf, 30 * kMs).status, IoStatus::timeout);  // `< 03 00` waits for `> 03`
  EXPECT_EQ(clock.now_ns(), 30 * kMs);
  t.discard_input();                                                // nothing has "arrived" yet
  const std::uint8_t reset[] = {0x03};
  ASSERT_EQ(t.write_all(reset).status, IoStatus::ok);
  auto r = t.read_some(buf, 30 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 2u);
  const std::uint8_t half[] = {0x3f};
  ASSERT_EQ(t.write_all(half).status, IoStatus::ok);
  EXPECT_EQ(t.read_some(buf, 30 * kMs).status, IoStatus::timeout);  // `?` alone is not the whole `?G`
  const std::uint8_t rest[] = {0x47};
  ASSERT_EQ(t.write_all(rest).status, IoStatus::ok);
  r = t.read_some(buf, 30 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 5u);
  EXPECT_EQ(t.read_some(buf, 0).status, IoStatus::gone);
  const ReplayReport rep = t.check_writes();
  EXPECT_TRUE(rep.ok()) << rep.summary();
  EXPECT_EQ(rep.writes_matched, 2u);
  EXPECT_EQ(rep.chunks_total, 2u);
}

TEST(ReplayTransport, CheckWritesReportsMismatchMissingAndExtra) {
  core::FakeClock clock;
  ReplayTransport wrong(script(), "r", {}, clock, advance(clock));
  const std::uint8_t bad[] = {0x03, 0x3f, 0x53};
  ASSERT_EQ(wrong.write_all(bad).status, IoStatus::ok);
  ReplayReport rep = wrong.check_writes();
  ASSERT_EQ(rep.mismatches.size(), 1u);
  EXPECT_EQ(rep.mismatches[0].line, 4);
  EXPECT_EQ(rep.mismatches[0].byte_offset, 1u);
  EXPECT_EQ(rep.mismatches[0].got_hex, "3f 53");
  EXPECT_EQ(rep.writes_matched, 1u);

  ReplayTransport shy(script(), "r", {}, clock, advance(clock));
  const std::uint8_t only_reset[] = {0x03};
  ASSERT_EQ(shy.write_all(only_reset).status, IoStatus::ok);
  rep = shy.check_writes();
  ASSERT_TRUE(rep.timed_out_chunk.has_value());
  EXPECT_EQ(rep.timed_out_line, 4);

  ReplayTransport chatty(script(), "r", {}, clock, advance(clock));
  const std::uint8_t more[] = {0x03, 0x3f, 0x47, 0x3f, 0x53};
  ASSERT_EQ(chatty.write_all(more).status, IoStatus::ok);
  rep = chatty.check_writes();
  EXPECT_EQ(rep.extra_bytes, std::vector<std::uint8_t>({0x3f, 0x53}));
  EXPECT_FALSE(rep.ok());
}

}  // namespace
}  // namespace graspd::drivers::transport
