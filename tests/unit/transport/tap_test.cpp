// Tap decorators: every chunk read and written reaches the callback with its direction and time, and the inner
// transport's results pass through unchanged.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/transport/candump.hpp"
#include "drivers/transport/fake.hpp"
#include "drivers/transport/tap.hpp"

namespace graspd::drivers::transport {
namespace {

struct Seen {
  Direction direction;
  std::vector<std::uint8_t> bytes;
  core::Nanos host_ns;
  bool is_can;
  std::uint32_t can_id;
  bool can_extended;
};

TapCallback collect(std::vector<Seen>& out) {
  return [&out](const TapChunk& c) {
    out.push_back({c.direction, std::vector<std::uint8_t>(c.bytes.begin(), c.bytes.end()), c.host_ns, c.is_can,
                   c.can_id, c.can_extended});
  };
}

TEST(TapByteTransport, HandsReadsWithArrivalTimeAndWritesWithCompletionTime) {
  core::FakeClock clock(1000);
  auto fake = std::make_unique<FakeByteTransport>(clock, "fake-glove");
  FakeByteTransport* f = fake.get();
  f->push_bytes({0x47, 0x01}).push_gap(500).push_bytes({0x00});
  std::vector<Seen> seen;
  TapByteTransport tap(std::move(fake), collect(seen), clock);
  EXPECT_EQ(tap.name(), "fake-glove");

  const std::vector<std::uint8_t> cmd{'G'};
  ASSERT_EQ(tap.write_all(cmd).status, IoStatus::ok);
  std::uint8_t buf[16];
  IoResult a = tap.read_some(buf, 100);
  ASSERT_EQ(a.status, IoStatus::ok);
  ASSERT_EQ(a.bytes, 2u);
  clock.advance(7);
  IoResult b = tap.read_some(buf, 1000);  // crosses the 500 ns gap
  ASSERT_EQ(b.status, IoStatus::ok);

  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].direction, Direction::to_device);
  EXPECT_EQ(seen[0].bytes, cmd);
  EXPECT_EQ(seen[0].host_ns, 1000);
  EXPECT_FALSE(seen[0].is_can);
  EXPECT_EQ(seen[1].direction, Direction::from_device);
  EXPECT_EQ(seen[1].bytes, (std::vector<std::uint8_t>{0x47, 0x01}));
  EXPECT_EQ(seen[1].host_ns, a.host_ns);
  EXPECT_EQ(seen[2].bytes, (std::vector<std::uint8_t>{0x00}));
  EXPECT_EQ(seen[2].host_ns, b.host_ns);
  EXPECT_GT(seen[2].host_ns, seen[1].host_ns);
  EXPECT_EQ(f->written_bytes(), cmd);  // the write reached the inner transport
}

TEST(TapByteTransport, TimeoutsGoneAndDiscardedInputAreNotHandedOver) {
  core::FakeClock clock;
  auto fake = std::make_unique<FakeByteTransport>(clock);
  FakeByteTransport* f = fake.get();
  f->push_bytes({1, 2, 3});
  std::vector<Seen> seen;
  TapByteTransport tap(std::move(fake), collect(seen), clock);
  tap.discard_input();  // the queued bytes were never read
  std::uint8_t buf[8];
  EXPECT_EQ(tap.read_some(buf, 10).status, IoStatus::timeout);
  f->push_gone();
  EXPECT_EQ(tap.read_some(buf, 10).status, IoStatus::gone);
  EXPECT_EQ(tap.write_all(std::vector<std::uint8_t>{9}).status, IoStatus::gone);
  EXPECT_TRUE(seen.empty());
  EXPECT_EQ(f->discards(), 1u);
}

TEST(TapByteTransport, AFailedWriteThatMovedNothingIsNotHandedOver) {
  core::FakeClock clock;
  auto fake = std::make_unique<FakeByteTransport>(clock);
  fake->fail_next_write(IoStatus::error, 5, "EIO");
  std::vector<Seen> seen;
  TapByteTransport tap(std::move(fake), collect(seen), clock);
  IoResult r = tap.write_all(std::vector<std::uint8_t>{1, 2});
  EXPECT_EQ(r.status, IoStatus::error);
  EXPECT_EQ(r.error, 5);
  EXPECT_TRUE(seen.empty());
}

TEST(TapByteTransport, NullCallbackIsAPassThrough) {
  core::FakeClock clock;
  auto fake = std::make_unique<FakeByteTransport>(clock);
  fake->push_bytes({4, 5});
  TapByteTransport tap(std::move(fake), nullptr, clock);
  std::uint8_t buf[4];
  IoResult r = tap.read_some(buf, 10);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 2u);
  EXPECT_EQ(buf[1], 5);
}

CandumpEntry entry(std::uint32_t id, bool extended, std::vector<std::uint8_t> data, core::Nanos t_ns) {
  CandumpEntry e;
  e.interface = "can0";
  e.time_ns = t_ns;
  e.frame.id = id;
  e.frame.extended = extended;
  e.frame.dlc = static_cast<std::uint8_t>(data.size());
  std::copy(data.begin(), data.end(), e.frame.data.begin());
  e.frame.host_ns = t_ns;
  return e;
}

TEST(TapCanTransport, HandsFramesBothWaysWithIdAndDlcBytes) {
  core::FakeClock clock(50);
  std::vector<CandumpEntry> log{entry(0x301, false, {0xA, 0xB, 0xC}, 2000),
                                entry(0x1ABCDE01, true, {}, 3000)};
  ReplayOptions options;
  options.pacing = ReplayPacing::fast;
  options.host_base_ns = 100;
  auto replay = std::make_unique<CandumpReplay>(log, "candump:test", options, clock);
  CandumpReplay* inner = replay.get();
  std::vector<Seen> seen;
  TapCanTransport tap(std::move(replay), collect(seen), clock);
  EXPECT_EQ(tap.name(), "candump:test");

  CanFrame out;
  ASSERT_EQ(tap.read_frame(out, 1000).status, IoStatus::ok);
  ASSERT_EQ(tap.read_frame(out, 1000).status, IoStatus::ok);
  EXPECT_EQ(tap.read_frame(out, 1000).status, IoStatus::gone);  // end of the log: not handed over
  CanFrame cmd;
  cmd.id = 0x300;
  cmd.dlc = 2;
  cmd.data[0] = 0x01;
  cmd.data[1] = 0x02;
  clock.set(9000);
  ASSERT_EQ(tap.write_frame(cmd).status, IoStatus::ok);

  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].direction, Direction::from_device);
  EXPECT_TRUE(seen[0].is_can);
  EXPECT_EQ(seen[0].can_id, 0x301u);
  EXPECT_FALSE(seen[0].can_extended);
  EXPECT_EQ(seen[0].bytes, (std::vector<std::uint8_t>{0xA, 0xB, 0xC}));
  EXPECT_EQ(seen[0].host_ns, log[0].frame.host_ns + options.host_base_ns);
  EXPECT_EQ(seen[1].can_id, 0x1ABCDE01u);
  EXPECT_TRUE(seen[1].can_extended);
  EXPECT_TRUE(seen[1].bytes.empty());
  EXPECT_EQ(seen[2].direction, Direction::to_device);
  EXPECT_EQ(seen[2].can_id, 0x300u);
  EXPECT_EQ(seen[2].bytes, (std::vector<std::uint8_t>{0x01, 0x02}));
  EXPECT_EQ(seen[2].host_ns, 9000);
  ASSERT_EQ(inner->writes().size(), 1u);
  EXPECT_EQ(inner->writes()[0].id, 0x300u);
}

}  // namespace
}  // namespace graspd::drivers::transport
