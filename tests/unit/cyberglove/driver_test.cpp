// CyberGlove driver on the fake transport (FakeClock, deterministic), answered by the emulator state machine:
// start-up sequence, a glove left streaming, a glove that never answers, eg, silence and loss -> reconnect.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/cyberglove/emulator.hpp"
#include "drivers/transport/fake.hpp"
#include "fusion/clock.hpp"

namespace graspd::drivers::cyberglove {
namespace {

using Bytes = std::vector<std::uint8_t>;
using transport::FakeByteTransport;

// A fake port with the emulator behind it: writes go to the emulator, its replies are queued as input, and when
// it starts streaming `records_per_stream` records are queued one period apart.
struct FakeGlove {
  explicit FakeGlove(EmulatorConfig cfg = {}) : emu(cfg, clock.now_ns()) {
    fake.on_write([this](std::span<const std::uint8_t> w, FakeByteTransport& self) {
      if (!answering) return;
      Bytes out;
      const bool was_streaming = emu.streaming();
      emu.receive(w, clock.now_ns(), out);
      if (!out.empty()) self.push_bytes(out);
      if (emu.next_due_ns() != std::numeric_limits<core::Nanos>::max() && !emu.streaming()) {  // Ctrl-R
        self.push_gap(emu.next_due_ns() - clock.now_ns());
        out.clear();
        emu.advance(emu.next_due_ns(), out);
        self.push_bytes(out);
      }
      if (emu.streaming() && !was_streaming) queue_stream(self);
    });
  }
  void queue_stream(FakeByteTransport& self) {
    core::Nanos t = clock.now_ns();
    for (int i = 0; i < records_per_stream; ++i) {
      const core::Nanos due = emu.next_due_ns();
      self.push_gap(due - t);
      Bytes out;
      emu.advance(due, out);
      self.push_bytes(out);
      t = due;
    }
    if (gone_after_stream) self.push_gone();
  }
  TransportOpener opener() {
    return [this]() -> core::Result<std::unique_ptr<transport::ByteTransport>> {
      ++opens;
      if (opens > max_opens) return core::make_error(fake.name() + ": open: No such file or directory", 2);
      if (fake.is_gone()) fake.reconnect();
      return std::unique_ptr<transport::ByteTransport>(std::make_unique<BorrowedTransport>(fake));
    };
  }
  DriverConfig config() {
    DriverConfig c;
    c.sleep = [this](core::Nanos ns) { clock.advance(ns); };
    return c;
  }

  core::FakeClock clock{5 * core::kNsPerSec};
  FakeByteTransport fake{clock, "/dev/ttyFAKE0"};
  GloveEmulator emu;
  bool answering = true;
  int records_per_stream = 20;
  bool gone_after_stream = false;
  int opens = 0;
  int max_opens = 100;
};

std::vector<GloveSample> collect(Driver& d, int n, core::FakeClock& clock) {
  std::vector<GloveSample> out;
  const core::Nanos give_up = clock.now_ns() + 60 * core::kNsPerSec;
  while (static_cast<int>(out.size()) < n && clock.now_ns() < give_up) {
    auto r = d.next_sample(100 * core::kNsPerMs);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    if (!r.ok()) break;
    if (*r) out.push_back(**r);
  }
  return out;
}

TEST(CybergloveDriver, StartUpSendsTheProtocolSequenceAndStreams) {
  EmulatorConfig cfg;
  cfg.sensors = 18;
  FakeGlove g(cfg);
  Driver d(g.opener(), g.config(), g.clock);
  ASSERT_TRUE(d.start().ok());
  const std::vector<Bytes> want = {{0x03},       {'?', 'G'}, {'?', 'S'}, {'?', 'N'}, {'?', 'R'},
                                   {'T', 0x04, 0x80, 0x00, 0x01}, {'U', 1}, {'D', 1}, {'S'}};
  EXPECT_EQ(g.fake.writes(), want);
  EXPECT_EQ(d.info().sensors_in_glove, 18);
  EXPECT_EQ(d.info().reported, 18);  // from the glove, not a constant
  const auto samples = collect(d, 20, g.clock);
  ASSERT_EQ(samples.size(), 20u);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].record.count, 18);
    ASSERT_TRUE(samples[i].device_ns);
    EXPECT_EQ(*samples[i].device_ns - *samples[i - 1].device_ns, 10 * core::kNsPerMs);
    EXPECT_GT(samples[i].host_ns, samples[i - 1].host_ns);
  }
  EXPECT_EQ(d.health().records, 20u);
  EXPECT_EQ(d.health().bad_records, 0u);
}

TEST(CybergloveDriver, GloveLeftStreamingIsStoppedAndDrained) {
  FakeGlove g;
  Bytes out;
  g.emu.receive(Bytes{'D', 1, 'S'}, g.clock.now_ns(), out);  // someone left it streaming with timestamps
  for (int i = 1; i <= 5; ++i) g.emu.advance(g.clock.now_ns() + i * 10 * core::kNsPerMs, out);
  g.fake.push_bytes(Bytes(out.begin() + 2, out.end()));  // records already in the line (after the D echo)
  Driver d(g.opener(), g.config(), g.clock);
  auto s = d.start();
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(g.fake.writes().front(), Bytes{0x03});
  EXPECT_EQ(collect(d, 10, g.clock).size(), 10u);
  EXPECT_EQ(d.decoder_counters().discarded_bytes, 0u);
}

TEST(CybergloveDriver, GloveThatNeverAnswersFailsNamingPortStepAndBytes) {
  FakeGlove g;
  g.answering = false;
  Driver d(g.opener(), g.config(), g.clock);
  const core::Nanos t0 = g.clock.now_ns();
  auto s = d.start();
  ASSERT_FALSE(s.ok());
  const std::string& m = s.error().message;
  EXPECT_NE(m.find("/dev/ttyFAKE0"), std::string::npos) << m;
  EXPECT_NE(m.find("?G"), std::string::npos) << m;
  EXPECT_NE(m.find("sent 3f 47"), std::string::npos) << m;
  EXPECT_NE(m.find("received (nothing)"), std::string::npos) << m;
  EXPECT_NE(m.find("Ctrl-R"), std::string::npos) << m;
  std::vector<Bytes> want = {{0x03}, {'?', 'G'}, {'?', 'G'}, {'?', 'G'}, {0x12}, {'?', 'G'}, {'?', 'G'}, {'?', 'G'}};
  EXPECT_EQ(g.fake.writes(), want);
  EXPECT_LT(g.clock.now_ns() - t0, 10 * core::kNsPerSec);  // bounded
}

TEST(CybergloveDriver, UnpluggedGloveFailsStartUpWithItsStatus) {
  EmulatorConfig cfg;
  cfg.plugged = false;
  FakeGlove g(cfg);
  Driver d(g.opener(), g.config(), g.clock);
  auto s = d.start();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("status 1, want 3"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("received 3f 47 01 00"), std::string::npos) << s.error().message;
}

TEST(CybergloveDriver, EgRecordsAreSamplesAndCountAsErrors) {
  FakeGlove g;
  g.records_per_stream = 0;
  Driver d(g.opener(), g.config(), g.clock);
  ASSERT_TRUE(d.start().ok());
  g.emu.set_plugged(false);  // unplugged while streaming
  g.records_per_stream = 6;
  g.queue_stream(g.fake);
  const auto samples = collect(d, 6, g.clock);
  ASSERT_EQ(samples.size(), 6u);
  for (const auto& s : samples) EXPECT_EQ(s.record.error, 'g');
  EXPECT_EQ(d.health().errors, 6u);
}

TEST(CybergloveDriver, SilenceLeadsToReconnect) {
  FakeGlove g;
  Driver d(g.opener(), g.config(), g.clock);
  ASSERT_TRUE(d.start().ok());
  const auto samples = collect(d, 30, g.clock);  // 20, then silence, reconnect, 20 more
  EXPECT_EQ(samples.size(), 30u);
  EXPECT_EQ(d.health().silences, 1u);
  EXPECT_EQ(d.health().reconnects, 1u);
  EXPECT_EQ(g.opens, 2);
}

TEST(CybergloveDriver, ALateCallerGetsTheRecordsWaitingInsteadOfASilence) {
  FakeGlove g;
  g.records_per_stream = 0;
  Driver d(g.opener(), g.config(), g.clock);
  ASSERT_TRUE(d.start().ok());
  // The caller was held up for longer than the silence bound while the glove kept sending: its records wait in
  // the port.
  g.clock.advance(3 * DriverConfig{}.min_silence_ns + core::kNsPerSec);
  Bytes waiting;
  g.emu.advance(g.clock.now_ns(), waiting);
  ASSERT_FALSE(waiting.empty());
  g.fake.push_bytes(waiting);
  auto r = d.next_sample(100 * core::kNsPerMs);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->has_value()) << "the waiting records were not read";
  EXPECT_EQ(d.health().silences, 0u);
  EXPECT_EQ(d.health().reconnects, 0u);
  EXPECT_EQ(g.opens, 1);
}

TEST(CybergloveDriver, VanishedDeviceLeadsToReconnect) {
  FakeGlove g;
  g.gone_after_stream = true;
  Driver d(g.opener(), g.config(), g.clock);
  ASSERT_TRUE(d.start().ok());
  EXPECT_EQ(collect(d, 30, g.clock).size(), 30u);
  EXPECT_EQ(d.health().reconnects, 1u);
  EXPECT_EQ(d.health().silences, 0u);
}

TEST(CybergloveDriver, ReconnectGivesUpAfterTheConfiguredAttemptsWithBackoff) {
  FakeGlove g;
  g.gone_after_stream = true;
  g.max_opens = 1;
  auto cfg = g.config();
  std::vector<core::Nanos> sleeps;
  cfg.sleep = [&](core::Nanos ns) {
    sleeps.push_back(ns);
    g.clock.advance(ns);
  };
  cfg.max_reconnect_attempts = 4;
  Driver d(g.opener(), cfg, g.clock);
  ASSERT_TRUE(d.start().ok());
  core::Result<std::optional<GloveSample>> r = std::optional<GloveSample>{};
  for (int i = 0; i < 100 && r.ok(); ++i) r = d.next_sample(100 * core::kNsPerMs);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("gave up after 4 reconnect attempts"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("/dev/ttyFAKE0"), std::string::npos);
  EXPECT_EQ(sleeps, (std::vector<core::Nanos>{200'000'000, 400'000'000, 800'000'000, 1'600'000'000}));
}

}  // namespace
}  // namespace graspd::drivers::cyberglove

namespace graspd::drivers::cyberglove {
namespace {

// The CyberGlove III hi-res stream has no tick timestamp; its time code is the device time, and fusion's clock
// fitted on it removes arrival jitter that the arrival times alone keep.
TEST(CybergloveDriver, HiresTimeCodeIsDeviceTimeAndFusionsClockDejittersWithIt) {
  EmulatorConfig cfg;
  cfg.hires = true;
  FakeGlove g(cfg);
  g.records_per_stream = 400;
  DriverConfig dc = g.config();
  dc.hires = true;
  Driver d(g.opener(), dc, g.clock);
  ASSERT_TRUE(d.start().ok());
  EXPECT_EQ(d.info().period_ns, core::kNsPerSec / 90);
  const auto samples = collect(d, 400, g.clock);
  ASSERT_EQ(samples.size(), 400u);
  const core::Nanos sub_ns = core::kNsPerSec / 90;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_TRUE(samples[i].device_ns) << i;
    EXPECT_NEAR(static_cast<double>(*samples[i].device_ns - *samples[i - 1].device_ns), sub_ns, 1.0) << i;
  }
  // ±2 ms of arrival jitter (deterministic) on top of the true arrival times.
  fusion::StreamClock with_device, arrival_only;
  std::uint64_t lcg = 12345;
  double worst_device = 0.0, worst_arrival = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto jitter = static_cast<core::Nanos>(static_cast<double>(lcg >> 11) * 0x1.0p-53 * 4e6 - 2e6);
    const core::Nanos arrival = samples[i].host_ns + jitter;
    const core::Nanos a = with_device.map(samples[i].device_ns, arrival);
    const core::Nanos b = arrival_only.map(std::nullopt, arrival);
    if (i < 200) continue;  // the fit's warm-up window
    worst_device = std::max(worst_device, std::fabs(static_cast<double>(a - samples[i].host_ns)));
    worst_arrival = std::max(worst_arrival, std::fabs(static_cast<double>(b - samples[i].host_ns)));
  }
  EXPECT_LT(worst_device, 0.5e6) << "ns: the time code's fit";
  EXPECT_GT(worst_arrival, 1.5e6) << "ns: arrival times keep the jitter";
}

}  // namespace
}  // namespace graspd::drivers::cyberglove
