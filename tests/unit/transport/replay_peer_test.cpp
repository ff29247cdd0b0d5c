// ReplayPeer over a real pty: plays '<' lines, checks the driver's writes against '>' lines (with line numbers and
// byte offsets), copes with retries, times out bounded, hangs up at the end; pacing on a FakeClock.
#include "drivers/transport/replay_peer.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <future>
#include <sstream>

#include "drivers/transport/fake.hpp"
#include "drivers/transport/pty.hpp"
#include "drivers/transport/serial.hpp"
#include "io_helpers.hpp"
#include "tests/support/read_text.hpp"

namespace graspd::drivers::transport {
namespace {

using testing::read_exactly;
constexpr core::Nanos kMs = core::kNsPerMs;

Capture handshake() {
  auto cap = parse_capture(
      graspd::testing::read_text(std::string(GRASPD_SOURCE_DIR) + "/tests/unit/transport/data/glove_handshake.cap"));
  EXPECT_TRUE(cap) << cap.error().message;
  return cap.value();
}

// The peer on a pty master in a thread, the "driver" on the slave in the test.
struct Harness {
  std::unique_ptr<PtyPair> pty;
  std::unique_ptr<SerialPort> port;
  std::unique_ptr<ReplayPeer> peer;
  std::future<ReplayReport> report;

  explicit Harness(Capture script, ReplayPeerOptions opt = {}) {
    auto p = PtyPair::open();
    EXPECT_TRUE(p) << p.error().message;
    pty = std::move(p.value());
    auto s = SerialPort::open(pty->slave_path(), SerialConfig{});
    EXPECT_TRUE(s) << s.error().message;
    port = std::move(s.value());
    peer = std::make_unique<ReplayPeer>(*pty, std::move(script), opt);
    peer->set_close_hook([this] { pty->close_when_drained(); });
    report = std::async(std::launch::async, [this] { return peer->run(); });
  }
  ReplayReport finish() {
    if (report.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
      peer->request_stop();
    }
    return report.get();
  }
  void write(std::initializer_list<std::uint8_t> b) {
    ASSERT_EQ(port->write_all(std::vector<std::uint8_t>(b)).status, IoStatus::ok);
  }
};

TEST(ReplayPeer, DriverThatFollowsTheScriptMatchesAndSeesGoneAtTheEnd) {
  Harness h(handshake());
  h.write({0x03});
  EXPECT_EQ(read_exactly(*h.port, 2), std::vector<std::uint8_t>({0x03, 0x00}));
  h.write({0x3f, 0x47});
  // The capture holds a retry: the peer waits for the second `?G` before answering.
  std::uint8_t buf[8];
  EXPECT_EQ(h.port->read_some(buf, 50 * kMs).status, IoStatus::timeout);
  h.write({0x3f, 0x47});
  EXPECT_EQ(read_exactly(*h.port, 8),
            std::vector<std::uint8_t>({0x3f, 0x47, 0x00, 0x00, 0x47, 0x11, 0x13, 0x00}));
  IoStatus last = IoStatus::ok;
  read_exactly(*h.port, 1, 2 * core::kNsPerSec, &last);
  EXPECT_EQ(last, IoStatus::gone);
  const ReplayReport rep = h.finish();
  EXPECT_TRUE(rep.ok()) << rep.summary();
  EXPECT_EQ(rep.writes_matched, 3u);
  EXPECT_EQ(rep.chunks_done, 6u);
}

TEST(ReplayPeer, CoalescedDriverWritesStillMatchChunkByChunk) {
  Harness h(handshake());
  h.write({0x03});
  read_exactly(*h.port, 2);
  h.write({0x3f, 0x47, 0x3f, 0x47});  // both tries in one write
  EXPECT_EQ(read_exactly(*h.port, 8).size(), 8u);
  const ReplayReport rep = h.finish();
  EXPECT_TRUE(rep.ok()) << rep.summary();
  EXPECT_EQ(rep.writes_matched, 3u);
}

TEST(ReplayPeer, ReportsAMismatchWithLineAndByteOffset) {
  Harness h(handshake());
  h.write({0x03});
  read_exactly(*h.port, 2);
  h.write({0x3f, 0x48});
  h.write({0x3f, 0x47});
  read_exactly(*h.port, 8);
  const ReplayReport rep = h.finish();
  EXPECT_FALSE(rep.ok());
  ASSERT_EQ(rep.mismatches.size(), 1u);
  EXPECT_EQ(rep.mismatches[0].line, 8);
  EXPECT_EQ(rep.mismatches[0].chunk, 2u);
  EXPECT_EQ(rep.mismatches[0].byte_offset, 1u);
  EXPECT_EQ(rep.mismatches[0].expected_hex, "3f 47");
  EXPECT_EQ(rep.mismatches[0].got_hex, "3f 48");
  EXPECT_NE(rep.summary().find("line 8"), std::string::npos) << rep.summary();
}

TEST(ReplayPeer, TimesOutBoundedWhenTheDriverNeverWrites) {
  ReplayPeerOptions opt;
  opt.expect_timeout_ns = 100 * kMs;
  const core::Nanos t0 = core::monotonic_now_ns();
  Harness h(handshake(), opt);
  h.write({0x03});
  read_exactly(*h.port, 2);
  h.write({0x3f});  // half a command, then silence
  const ReplayReport rep = h.finish();
  EXPECT_LT(core::monotonic_now_ns() - t0, 2 * core::kNsPerSec);
  ASSERT_TRUE(rep.timed_out_chunk.has_value()) << rep.summary();
  EXPECT_EQ(*rep.timed_out_chunk, 2u);
  EXPECT_EQ(rep.timed_out_line, 8);
  EXPECT_EQ(rep.timed_out_got_hex, "3f");
  EXPECT_FALSE(rep.ok());
  IoStatus last = IoStatus::ok;
  read_exactly(*h.port, 1, core::kNsPerSec, &last);
  EXPECT_EQ(last, IoStatus::gone);  // hung up even after a failure
}

TEST(ReplayPeer, ExtraDriverWritesAfterTheScriptAreReported) {
  auto cap = parse_capture("# graspd-capture 1\n0.0 > 01\n0.1 < 02\n");
  ASSERT_TRUE(cap);
  ReplayPeerOptions opt;
  opt.drain_ns = 200 * kMs;
  Harness h(cap.value(), opt);
  h.write({0x01});
  read_exactly(*h.port, 1);
  h.write({0x05, 0x06});
  const ReplayReport rep = h.finish();
  EXPECT_EQ(rep.extra_bytes, std::vector<std::uint8_t>({0x05, 0x06}));
  EXPECT_FALSE(rep.ok());
}

TEST(ReplayPeer, TimedPacingWaitsTheScaledCaptureDeltas) {
  core::FakeClock clock;
  FakeByteTransport link(clock, "fake-pty");
  link.push_bytes({0x03});  // the driver's command, already there
  auto cap = parse_capture("# graspd-capture 1\n0.000000 > 03\n0.100000 < 03 00\n0.300000 < 0a\n");
  ASSERT_TRUE(cap);
  ReplayPeerOptions opt;
  opt.pacing = ReplayPacing::timed;
  opt.speed = 2.0;
  std::vector<core::Nanos> write_times;
  link.on_write([&](std::span<const std::uint8_t>, FakeByteTransport& self) {
    write_times.push_back(self.clock().now_ns());
  });
  ReplayPeer peer(link, cap.value(), opt, clock, [&clock](core::Nanos ns) { clock.advance(ns); });
  bool closed = false;
  peer.set_close_hook([&closed] { closed = true; });
  const ReplayReport rep = peer.run();
  EXPECT_TRUE(rep.ok()) << rep.summary();
  EXPECT_EQ(write_times, (std::vector<core::Nanos>{50 * kMs, 150 * kMs}));
  ASSERT_EQ(link.writes().size(), 2u);
  EXPECT_EQ(link.writes()[0], std::vector<std::uint8_t>({0x03, 0x00}));
  EXPECT_TRUE(closed);
}

TEST(ReplayPeer, ReportsTheTransportFailingUnderIt) {
  core::FakeClock clock;
  FakeByteTransport link(clock);
  link.push_gone();
  auto cap = parse_capture("# graspd-capture 1\n0.0 > 03\n");
  ASSERT_TRUE(cap);
  ReplayPeer peer(link, cap.value(), {}, clock, [&clock](core::Nanos ns) { clock.advance(ns); });
  const ReplayReport rep = peer.run();
  EXPECT_FALSE(rep.ok());
  EXPECT_NE(rep.transport_error.find("gone"), std::string::npos) << rep.summary();
}

}  // namespace
}  // namespace graspd::drivers::transport
