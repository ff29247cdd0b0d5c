// CaptureWriter and RecordingTransport: files that parse back with times relative to the start, both directions.
#include "drivers/transport/capture_writer.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "drivers/transport/fake.hpp"
#include "tests/support/read_text.hpp"

namespace graspd::drivers::transport {
namespace {

using graspd::testing::read_text;
TEST(CaptureWriter, WritesHeaderAndChunksRelativeToItsStart) {
  core::FakeClock clock(5 * core::kNsPerSec);
  const std::string path = ::testing::TempDir() + "/writer.cap";
  CaptureHeader h;
  h.set("device", "cyberglove");
  auto w = CaptureWriter::open(path, h, clock);
  ASSERT_TRUE(w) << w.error().message;
  const std::uint8_t cmd[] = {0x03};
  ASSERT_TRUE((*w)->append(Direction::to_device, cmd));
  clock.advance(51'200'000);
  // Flushed per chunk: readable before close.
  const std::uint8_t reply[] = {0x03, 0x00};
  ASSERT_TRUE((*w)->append(Direction::from_device, reply));
  auto cap = parse_capture(read_text(path));
  ASSERT_TRUE(cap) << cap.error().message;
  EXPECT_EQ(cap->header.get("device"), "cyberglove");
  EXPECT_EQ(cap->header.get_int("host_start_ns"), 5 * core::kNsPerSec);
  ASSERT_EQ(cap->chunks.size(), 2u);
  EXPECT_EQ(cap->chunks[0].t_ns, 0);
  EXPECT_EQ(cap->chunks[1].t_ns, 51'200'000);
  EXPECT_EQ(cap->chunks[1].bytes, (std::vector<std::uint8_t>{0x03, 0x00}));
  EXPECT_EQ((*w)->chunks_written(), 2u);
}

TEST(CaptureWriter, ClampsTimesBeforeStartAndBackwards) {
  core::FakeClock clock(1'000'000);
  const std::string path = ::testing::TempDir() + "/clamp.cap";
  auto w = CaptureWriter::open(path, {}, clock);
  ASSERT_TRUE(w);
  const std::uint8_t b[] = {1};
  ASSERT_TRUE((*w)->append_at(Direction::from_device, b, 0));          // before start
  ASSERT_TRUE((*w)->append_at(Direction::from_device, b, 3'000'000));  // 2 ms
  ASSERT_TRUE((*w)->append_at(Direction::from_device, b, 2'000'000));  // backwards
  ASSERT_TRUE((*w)->close());
  auto cap = parse_capture(read_text(path));
  ASSERT_TRUE(cap) << cap.error().message;
  ASSERT_EQ(cap->chunks.size(), 3u);
  EXPECT_EQ(cap->chunks[0].t_ns, 0);
  EXPECT_EQ(cap->chunks[1].t_ns, 2'000'000);
  EXPECT_EQ(cap->chunks[2].t_ns, 2'000'000);
  EXPECT_FALSE((*w)->append(Direction::to_device, b));  // closed
}

TEST(CaptureWriter, OpenErrorNamesThePath) {
  auto w = CaptureWriter::open("/nonexistent-dir/x.cap", {});
  ASSERT_FALSE(w);
  EXPECT_NE(w.error().message.find("/nonexistent-dir/x.cap"), std::string::npos);
  EXPECT_NE(w.error().message.find("open"), std::string::npos);
}

TEST(RecordingTransport, LogsReadsAndWritesWithTheirTimes) {
  core::FakeClock clock(10 * core::kNsPerSec);
  FakeByteTransport fake(clock);
  fake.on_write([](std::span<const std::uint8_t> w, FakeByteTransport& self) {
    if (w.size() == 1 && w[0] == 0x03) self.push_gap(20 * core::kNsPerMs).push_bytes({0x03, 0x00});
  });
  const std::string path = ::testing::TempDir() + "/recording.cap";
  auto w = CaptureWriter::open(path, {}, clock);
  ASSERT_TRUE(w);
  RecordingTransport rec(fake, **w);
  EXPECT_EQ(rec.name(), "fake");
  const std::uint8_t cmd[] = {0x03};
  ASSERT_EQ(rec.write_all(cmd).status, IoStatus::ok);
  std::uint8_t buf[16];
  auto r = rec.read_some(buf, 100 * core::kNsPerMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 2u);
  EXPECT_EQ(rec.read_some(buf, 5 * core::kNsPerMs).status, IoStatus::timeout);  // nothing logged
  EXPECT_TRUE(rec.log_status());
  auto cap = parse_capture(read_text(path));
  ASSERT_TRUE(cap) << cap.error().message;
  ASSERT_EQ(cap->chunks.size(), 2u);
  EXPECT_EQ(cap->chunks[0].dir, Direction::to_device);
  EXPECT_EQ(cap->chunks[0].t_ns, 0);
  EXPECT_EQ(cap->chunks[1].dir, Direction::from_device);
  EXPECT_EQ(cap->chunks[1].t_ns, 20 * core::kNsPerMs);
  EXPECT_EQ(cap->chunks[1].bytes, (std::vector<std::uint8_t>{0x03, 0x00}));
}

TEST(RecordingTransport, KeepsTheFirstLoggingFailureWithoutFailingTheTransport) {
  core::FakeClock clock;
  FakeByteTransport fake(clock);
  auto w = CaptureWriter::open(::testing::TempDir() + "/closed.cap", {}, clock);
  ASSERT_TRUE(w);
  ASSERT_TRUE((*w)->close());
  RecordingTransport rec(fake, **w);
  const std::uint8_t cmd[] = {0x3f, 0x47};
  EXPECT_EQ(rec.write_all(cmd).status, IoStatus::ok);
  EXPECT_FALSE(rec.log_status());
  EXPECT_NE(rec.log_status().error().message.find("closed.cap"), std::string::npos);
}

}  // namespace
}  // namespace graspd::drivers::transport
