// Tests of the Gypsy driver on fake transports and a FakeClock: samples and device time, health counters,
// silence, reconnect with backoff, messages naming the port, and the CAN path.
#include <gtest/gtest.h>

#include <deque>
#include <memory>
#include <vector>

#include "drivers/gypsy/driver.hpp"
#include "drivers/transport/fake.hpp"

namespace graspd::drivers::gypsy {
namespace {

using transport::ByteTransport;
using transport::FakeByteTransport;
using transport::IoResult;
using transport::IoStatus;

// Lends a FakeByteTransport to the driver (which owns what its opener returns).
class Borrowed final : public ByteTransport {
 public:
  explicit Borrowed(FakeByteTransport& inner) : inner_(inner) {}
  const std::string& name() const override { return inner_.name(); }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos t) override { return inner_.read_some(into, t); }
  IoResult write_all(std::span<const std::uint8_t> b) override { return inner_.write_all(b); }
  void discard_input() override { inner_.discard_input(); }

 private:
  FakeByteTransport& inner_;
};

Frame make_frame(std::uint16_t counter, int channels = 7) {
  Frame f;
  f.counter = counter;
  f.channel_count = static_cast<std::uint8_t>(channels);
  for (int i = 0; i < channels; ++i) f.channels[i] = static_cast<std::uint16_t>(100 * i + counter % 100);
  return f;
}

DriverConfig no_flush() {
  DriverConfig c;
  c.flush_on_open = false;  // the tests script input before the first open
  return c;
}

struct Rig {
  core::FakeClock clock{1'000 * core::kNsPerSec};
  FakeByteTransport fake{clock, "/dev/ttyFAKE0"};
  int opens = 0;
  int fail_opens = 0;  // the next this many opens fail
  std::vector<core::ExoSample> samples;
  std::unique_ptr<Driver> driver;

  explicit Rig(DriverConfig config = no_flush()) {
    driver = Driver::serial(
        "/dev/ttyFAKE0",
        [this]() -> core::Result<std::unique_ptr<ByteTransport>> {
          ++opens;
          if (fail_opens > 0) {
            --fail_opens;
            return core::make_error("/dev/ttyFAKE0: open: No such file or directory", 2);
          }
          if (fake.is_gone()) fake.reconnect();
          return std::unique_ptr<ByteTransport>(std::make_unique<Borrowed>(fake));
        },
        config, clock, [this](core::Nanos ns) { clock.advance(ns); });
  }
  void push(std::uint16_t counter, int channels = 7) { fake.push_bytes(encode_serial(make_frame(counter, channels))); }
  void run(core::Nanos ns) {
    driver->run_for(ns, [this](const core::ExoSample& s) { samples.push_back(s); });
  }
};

TEST(GypsyDriver, DeliversSamplesWithHostTimeCounterAndDeviceTime) {
  Rig rig;
  rig.driver->poll_once({});  // opens
  const core::Nanos t0 = rig.clock.now_ns();
  rig.push(10);
  rig.fake.push_gap(8 * core::kNsPerMs);
  rig.push(11);
  rig.run(30 * core::kNsPerMs);
  ASSERT_EQ(rig.samples.size(), 2u);
  EXPECT_EQ(rig.samples[0].host_ns, t0);
  EXPECT_EQ(rig.samples[1].host_ns, t0 + 8 * core::kNsPerMs);
  EXPECT_EQ(rig.samples[0].counter, 10);
  EXPECT_EQ(rig.samples[0].device_ns, 10 * core::kNsPerSec / 120);
  EXPECT_EQ(rig.samples[1].device_ns, 11 * core::kNsPerSec / 120);
  EXPECT_EQ(rig.samples[1].channels, 7);
  EXPECT_EQ(rig.samples[1].raw[3], 311);
  EXPECT_FALSE(rig.samples[1].gyro.has_value());
  EXPECT_EQ(rig.driver->health().state, LinkState::streaming);
  EXPECT_EQ(rig.driver->health().frames, 2u);
}

TEST(GypsyDriver, DeviceTimeKeepsGrowingAcrossTheCounterWrap) {
  Rig rig;
  for (std::uint16_t c : {65534, 65535, 0, 1}) rig.push(c);
  rig.run(50 * core::kNsPerMs);
  ASSERT_EQ(rig.samples.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(rig.samples[i].device_ns, static_cast<core::Nanos>(65534 + i) * core::kNsPerSec / 120) << i;
  }
  EXPECT_EQ(rig.driver->health().gaps, 0u);
}

TEST(GypsyDriver, HealthCountsGarbageBadFramesAndGaps) {
  Rig rig;
  rig.push(1);
  rig.fake.push_bytes({0x00, 0x13, 0x47});
  std::vector<std::uint8_t> bad = encode_serial(make_frame(2));
  bad[9] ^= 0x01;
  rig.fake.push_bytes(bad);
  rig.push(5);
  rig.run(50 * core::kNsPerMs);
  const Health& h = rig.driver->health();
  EXPECT_EQ(h.frames, 2u);
  EXPECT_EQ(h.discarded_bytes, 3u + bad.size());
  EXPECT_EQ(h.bad_frames, 1u);
  EXPECT_EQ(h.gaps, 1u);
  EXPECT_EQ(h.lost_frames, 3u);
  EXPECT_GE(h.resyncs, 1u);
}

TEST(GypsyDriver, GoneClosesAndReopensWithBackoffAndCountsAReconnect) {
  Rig rig;
  rig.push(1);
  rig.fake.push_gone();
  rig.driver->poll_once({});  // open
  rig.driver->poll_once([&](const core::ExoSample& s) { rig.samples.push_back(s); });
  rig.driver->poll_once({});  // gone
  EXPECT_EQ(rig.driver->health().state, LinkState::closed);
  EXPECT_NE(rig.driver->health().last_error.find("/dev/ttyFAKE0"), std::string::npos);
  EXPECT_NE(rig.driver->health().last_error.find("gone"), std::string::npos);
  const core::Nanos lost_at = rig.clock.now_ns();
  rig.fail_opens = 2;  // the device is still away for two attempts: 100 ms, then 200 ms, then 400 ms
  while (rig.opens < 4) rig.driver->poll_once({});
  EXPECT_EQ(rig.clock.now_ns() - lost_at, 700 * core::kNsPerMs);
  EXPECT_EQ(rig.driver->health().open_failures, 2u);
  EXPECT_EQ(rig.driver->health().reconnects, 1u);
  EXPECT_EQ(rig.driver->health().state, LinkState::opened);
  rig.push(2);
  rig.run(10 * core::kNsPerMs);
  EXPECT_EQ(rig.samples.size(), 2u);
}

TEST(GypsyDriver, BackoffIsCappedAndResetByAGoodFrame) {
  DriverConfig cfg = no_flush();
  cfg.backoff_max_ns = 300 * core::kNsPerMs;
  Rig rig(cfg);
  rig.fail_opens = 4;  // 100, 200, 300, 300
  const core::Nanos t0 = rig.clock.now_ns();
  while (rig.opens < 5) rig.driver->poll_once({});
  EXPECT_EQ(rig.clock.now_ns() - t0, 900 * core::kNsPerMs);
  EXPECT_EQ(rig.driver->health().reconnects, 0u);  // it was never connected: not a re-connect
  EXPECT_NE(rig.driver->health().last_error.find("open"), std::string::npos);
}

TEST(GypsyDriver, SilenceIsReportedThenTheLinkIsReopened) {
  Rig rig;
  rig.push(1);
  rig.run(100 * core::kNsPerMs);
  EXPECT_EQ(rig.driver->health().state, LinkState::streaming);
  rig.run(200 * core::kNsPerMs);
  EXPECT_EQ(rig.driver->health().state, LinkState::silent);
  EXPECT_EQ(rig.driver->health().silences, 1u);
  EXPECT_EQ(rig.opens, 1);
  rig.run(2 * core::kNsPerSec);
  EXPECT_GE(rig.opens, 2);
  EXPECT_EQ(rig.driver->health().reconnects, 1u);
  EXPECT_NE(rig.driver->health().last_error.find("silent"), std::string::npos);
  rig.push(2);
  rig.run(30 * core::kNsPerMs);
  EXPECT_EQ(rig.driver->health().state, LinkState::streaming);
}

TEST(GypsyDriver, RateIsMeasuredOverASecondOfHostTime) {
  Rig rig;
  for (int i = 0; i < 130; ++i) {
    rig.push(static_cast<std::uint16_t>(i));
    rig.fake.push_gap(core::kNsPerSec / 120);
  }
  rig.run(1200 * core::kNsPerMs);
  EXPECT_NEAR(rig.driver->health().rate_hz, 120.0, 1.0);
}

TEST(GypsyDriver, AFrameCutByALossIsCountedAndTheGapAcrossTheReconnectIsSeen) {
  Rig rig;
  rig.push(1);
  std::vector<std::uint8_t> half = encode_serial(make_frame(2));
  half.resize(9);
  rig.fake.push_bytes(half);
  rig.fake.push_gone();
  rig.run(50 * core::kNsPerMs);
  rig.run(200 * core::kNsPerMs);  // reopened
  rig.push(4);
  rig.run(50 * core::kNsPerMs);
  const Health& h = rig.driver->health();
  EXPECT_EQ(h.frames, 2u);
  EXPECT_EQ(h.bad_frames, 1u);
  EXPECT_EQ(h.discarded_bytes, 9u);
  EXPECT_EQ(h.gaps, 1u);
  EXPECT_EQ(h.lost_frames, 2u);
}

TEST(GypsyDriver, BytesQueuedBeforeTheOpenAreFlushedByDefault) {
  Rig rig(DriverConfig{});
  rig.push(1);  // stale: arrived before the driver opened the port
  rig.driver->poll_once({});
  EXPECT_EQ(rig.fake.discards(), 1u);
  rig.push(2);
  rig.run(30 * core::kNsPerMs);
  ASSERT_EQ(rig.samples.size(), 1u);
  EXPECT_EQ(rig.samples[0].counter, 2);
}

// A CAN bus that plays a queue of frames, then reports gone.
class FakeCan final : public transport::CanTransport {
 public:
  FakeCan(core::FakeClock& clock, std::deque<transport::CanFrame> frames) : clock_(clock), frames_(std::move(frames)) {}
  const std::string& name() const override { return name_; }
  IoResult read_frame(transport::CanFrame& out, core::Nanos timeout_ns) override {
    if (frames_.empty()) return {IoStatus::gone, 0, clock_.now_ns(), 0, "vcan0: interface down"};
    (void)timeout_ns;
    out = frames_.front();
    frames_.pop_front();
    clock_.advance(100 * core::kNsPerUs);
    out.host_ns = clock_.now_ns();
    return {IoStatus::ok, 1, out.host_ns, 0, {}};
  }
  IoResult write_frame(const transport::CanFrame&) override { return {}; }

 private:
  core::FakeClock& clock_;
  std::deque<transport::CanFrame> frames_;
  std::string name_ = "vcan0";
};

TEST(GypsyDriver, CanPathDeliversReassembledFramesAndCountsAMissingGroup) {
  core::FakeClock clock;
  std::deque<transport::CanFrame> frames;
  for (std::uint16_t c : {7, 8, 9}) {
    for (const CanRecord& r : encode_can(make_frame(c, 7), 0x300)) {
      if (c == 8 && r.id == 0x302) continue;  // group 1 of frame 8 lost
      transport::CanFrame f;
      f.id = r.id;
      f.dlc = r.dlc;
      f.data = r.data;
      frames.push_back(f);
    }
  }
  DriverConfig cfg;
  cfg.can = CanConfig{0x300, 7};
  int opens = 0;
  auto driver = Driver::can(
      "vcan0",
      [&]() -> core::Result<std::unique_ptr<transport::CanTransport>> {
        if (opens++ > 0) return core::make_error("vcan0: no such CAN interface", 19);
        return std::unique_ptr<transport::CanTransport>(std::make_unique<FakeCan>(clock, frames));
      },
      cfg, clock, [&](core::Nanos ns) { clock.advance(ns); });
  std::vector<core::ExoSample> got;
  driver->run_for(50 * core::kNsPerMs, [&](const core::ExoSample& s) { got.push_back(s); });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].counter, 7);
  EXPECT_EQ(got[1].counter, 9);
  EXPECT_EQ(got[1].raw[6], 609);
  const Health& h = driver->health();
  EXPECT_EQ(h.bad_frames, 1u);
  EXPECT_EQ(h.gaps, 1u);
  EXPECT_EQ(h.device, "vcan0");
  EXPECT_NE(h.last_error.find("vcan0"), std::string::npos);
}

}  // namespace
}  // namespace graspd::drivers::gypsy
