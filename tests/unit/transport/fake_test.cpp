// FakeByteTransport: scripted input on a FakeClock (timeouts advance it), gone/error injection, write hook.
#include "drivers/transport/fake.hpp"

#include <gtest/gtest.h>

namespace graspd::drivers::transport {
namespace {

constexpr core::Nanos kMs = core::kNsPerMs;

TEST(FakeTransport, EmptyReadTimesOutAndAdvancesTheClockByTheTimeout) {
  core::FakeClock clock(1000);
  FakeByteTransport t(clock);
  std::uint8_t buf[4];
  EXPECT_EQ(t.read_some(buf, 250 * kMs).status, IoStatus::timeout);
  EXPECT_EQ(clock.now_ns(), 1000 + 250 * kMs);
  EXPECT_EQ(t.read_some(buf, -1).status, IoStatus::timeout);  // "forever" never hangs a test
  EXPECT_EQ(clock.now_ns(), 1000 + 250 * kMs);
}

TEST(FakeTransport, DeliversBlocksSplitByTheBufferNeverMerged) {
  core::FakeClock clock(7);
  FakeByteTransport t(clock);
  t.push_bytes({1, 2, 3}).push_bytes({4});
  std::uint8_t buf[2];
  auto r = t.read_some(buf, 0);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.bytes, 2u);
  EXPECT_EQ(r.host_ns, 7);
  EXPECT_EQ(buf[1], 2);
  r = t.read_some(buf, 0);
  EXPECT_EQ(r.bytes, 1u);
  EXPECT_EQ(buf[0], 3);
  r = t.read_some(buf, 0);
  EXPECT_EQ(r.bytes, 1u);
  EXPECT_EQ(buf[0], 4);
}

TEST(FakeTransport, GapsInsideTheTimeoutPassAndLongerGapsTimeOut) {
  core::FakeClock clock;
  FakeByteTransport t(clock);
  t.push_gap(30 * kMs).push_bytes({0xAA}).push_gap(300 * kMs).push_bytes({0xBB});
  std::uint8_t buf[4];
  auto r = t.read_some(buf, 100 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.host_ns, 30 * kMs);  // arrival after the gap
  r = t.read_some(buf, 100 * kMs);
  EXPECT_EQ(r.status, IoStatus::timeout);
  EXPECT_EQ(clock.now_ns(), 130 * kMs);
  r = t.read_some(buf, 100 * kMs);
  EXPECT_EQ(r.status, IoStatus::timeout);
  r = t.read_some(buf, 150 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(r.host_ns, 330 * kMs);
  EXPECT_EQ(buf[0], 0xBB);
}

TEST(FakeTransport, GoneIsStickyUntilReconnect) {
  core::FakeClock clock;
  FakeByteTransport t(clock, "/dev/fake0");
  t.push_bytes({1}).push_gone().push_bytes({2});
  std::uint8_t buf[4];
  EXPECT_EQ(t.read_some(buf, 0).status, IoStatus::ok);
  auto r = t.read_some(buf, 0);
  EXPECT_EQ(r.status, IoStatus::gone);
  EXPECT_NE(r.message.find("/dev/fake0"), std::string::npos);
  EXPECT_EQ(t.read_some(buf, 0).status, IoStatus::gone);
  const std::uint8_t w[] = {3};
  EXPECT_EQ(t.write_all(w).status, IoStatus::gone);
  EXPECT_TRUE(t.writes().empty());
  t.reconnect();
  EXPECT_EQ(t.read_some(buf, 0).status, IoStatus::timeout);  // queue cleared too
  EXPECT_EQ(t.write_all(w).status, IoStatus::ok);
}

TEST(FakeTransport, InjectedReadErrorHappensOnce) {
  core::FakeClock clock;
  FakeByteTransport t(clock);
  t.push_error(EOVERFLOW, "overrun").push_bytes({5});
  std::uint8_t buf[4];
  auto r = t.read_some(buf, 0);
  EXPECT_EQ(r.status, IoStatus::error);
  EXPECT_EQ(r.error, EOVERFLOW);
  EXPECT_NE(r.message.find("overrun"), std::string::npos);
  EXPECT_EQ(t.read_some(buf, 0).status, IoStatus::ok);
}

TEST(FakeTransport, WriteHookCanAnswerACommand) {
  core::FakeClock clock;
  FakeByteTransport t(clock);
  t.on_write([](std::span<const std::uint8_t> w, FakeByteTransport& self) {
    if (w.size() == 2 && w[0] == '?' && w[1] == 'S') self.push_gap(2 * kMs).push_bytes({'?', 'S', 22, 0});
  });
  const std::uint8_t q[] = {'?', 'S'};
  ASSERT_EQ(t.write_all(q).status, IoStatus::ok);
  std::uint8_t buf[8];
  auto r = t.read_some(buf, 10 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  ASSERT_EQ(r.bytes, 4u);
  EXPECT_EQ(buf[2], 22);
  EXPECT_EQ(clock.now_ns(), 2 * kMs);
  EXPECT_EQ(t.written_bytes(), std::vector<std::uint8_t>({'?', 'S'}));
}

TEST(FakeTransport, FailNextWriteFailsOnlyOnceAndRecordsNothing) {
  core::FakeClock clock;
  FakeByteTransport t(clock);
  t.fail_next_write(IoStatus::error, EAGAIN);
  const std::uint8_t w[] = {1, 2};
  auto r = t.write_all(w);
  EXPECT_EQ(r.status, IoStatus::error);
  EXPECT_EQ(r.error, EAGAIN);
  EXPECT_TRUE(t.writes().empty());
  EXPECT_EQ(t.write_all(w).status, IoStatus::ok);
  EXPECT_EQ(t.writes().size(), 1u);
}

TEST(FakeTransport, DiscardDropsArrivedBytesButNotLaterOnes) {
  core::FakeClock clock;
  FakeByteTransport t(clock);
  t.push_bytes({1}).push_bytes({2}).push_gap(kMs).push_bytes({3});
  t.discard_input();
  EXPECT_EQ(t.discards(), 1u);
  std::uint8_t buf[4];
  auto r = t.read_some(buf, 10 * kMs);
  ASSERT_EQ(r.status, IoStatus::ok);
  EXPECT_EQ(buf[0], 3);
}

}  // namespace
}  // namespace graspd::drivers::transport
