// The drivers' error texts say the device, the port, the step and the reason once: the transport's own words
// ("PORT: open: REASON", transport.hpp) get only the driver's name (and the device's, when it is not the port)
// before them, never a second "open:" or a second copy of the path.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/cyberglove/emulator.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/transport/fake.hpp"
#include "log_capture.hpp"

namespace graspd::drivers {
namespace {

const std::string kPort = "/dev/ttyFAKE0";
const std::string kNoSuchFile = kPort + ": open: No such file or directory";  // what the transport says

// How often `needle` occurs in `text`.
std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

gypsy::ByteOpener failing_opener() {
  return []() -> core::Result<std::unique_ptr<transport::ByteTransport>> { return core::make_error(kNoSuchFile, 2); };
}

TEST(GypsyDriverErrors, AFailedOpenNamedByItsPortSaysThePortAndTheStepOnce) {
  graspd::testing::LogCapture log;
  core::FakeClock clock;
  auto driver = gypsy::Driver::serial(kPort, failing_opener(), {}, clock, [&](core::Nanos ns) { clock.advance(ns); });
  driver->poll_once({});
  EXPECT_EQ(driver->health().last_error, "gypsy " + kNoSuchFile);
  const auto warns = log.lines_with("warning: ");
  ASSERT_EQ(warns.size(), 1u) << log.text();
  EXPECT_EQ(warns[0], "warning: gypsy " + kNoSuchFile + "; next attempt in 100 ms");
}

TEST(GypsyDriverErrors, AFailedOpenOfANamedDeviceAddsTheNameOnly) {
  core::FakeClock clock;
  auto driver = gypsy::Driver::serial("exo", failing_opener(), {}, clock, [&](core::Nanos ns) { clock.advance(ns); });
  driver->poll_once({});
  EXPECT_EQ(driver->health().last_error, "gypsy exo: " + kNoSuchFile);
}

// A CyberGlove emulator behind a fake port, as far as these tests need: it answers the start-up sequence and then
// streams `records` records, after which the port is gone; the port opens `max_opens` times.
struct FakeGlove {
  core::FakeClock clock{5 * core::kNsPerSec};
  transport::FakeByteTransport fake{clock, kPort};
  cyberglove::GloveEmulator emu{cyberglove::EmulatorConfig{}, clock.now_ns()};
  int records = 5;
  int opens = 0;
  int max_opens = 1;

  FakeGlove() {
    fake.on_write([this](std::span<const std::uint8_t> w, transport::FakeByteTransport& self) {
      std::vector<std::uint8_t> out;
      const bool was_streaming = emu.streaming();
      emu.receive(w, clock.now_ns(), out);
      self.push_bytes(out);
      if (emu.streaming() && !was_streaming) stream(self);
    });
  }
  void stream(transport::FakeByteTransport& self) {
    core::Nanos t = clock.now_ns();
    for (int i = 0; i < records; ++i) {
      const core::Nanos due = emu.next_due_ns();
      self.push_gap(due - t);
      std::vector<std::uint8_t> out;
      emu.advance(due, out);
      self.push_bytes(out);
      t = due;
    }
    self.push_gone();
  }
  cyberglove::TransportOpener opener() {
    return [this]() -> core::Result<std::unique_ptr<transport::ByteTransport>> {
      if (++opens > max_opens) return core::make_error(kNoSuchFile, 2);
      if (fake.is_gone()) fake.reconnect();
      return std::unique_ptr<transport::ByteTransport>(std::make_unique<cyberglove::BorrowedTransport>(fake));
    };
  }
  cyberglove::DriverConfig config() {
    cyberglove::DriverConfig c;
    c.sleep = [this](core::Nanos ns) { clock.advance(ns); };
    c.max_reconnect_attempts = 2;
    return c;
  }
};

TEST(CybergloveDriverErrors, AFailedStartSaysThePortAndTheStepOnce) {
  FakeGlove g;
  g.max_opens = 0;
  cyberglove::Driver d(g.opener(), g.config(), g.clock);
  const core::Status s = d.start();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "cyberglove " + kNoSuchFile);
  EXPECT_EQ(s.error().code, 2);
}

TEST(CybergloveDriverErrors, GivingUpQuotesTheLastFailedOpenWithoutRepeatingThePort) {
  FakeGlove g;
  cyberglove::Driver d(g.opener(), g.config(), g.clock);
  ASSERT_TRUE(d.start().ok());
  core::Result<std::optional<cyberglove::GloveSample>> r = std::optional<cyberglove::GloveSample>{};
  for (int i = 0; i < 100 && r.ok(); ++i) r = d.next_sample(100 * core::kNsPerMs);
  ASSERT_FALSE(r.ok());
  const std::string& m = r.error().message;
  EXPECT_EQ(m.rfind("cyberglove " + kPort + ": port device gone", 0), 0u) << m;
  EXPECT_NE(m.find("; gave up after 2 reconnect attempts; last: open: No such file or directory"), std::string::npos)
      << m;
  EXPECT_EQ(count(m, "open:"), 1u) << m;
}

}  // namespace
}  // namespace graspd::drivers
