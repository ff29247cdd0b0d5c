// What the Gypsy driver logs while its port is open and no frames come (suit off, cable to the suit loose): the
// first silence at warn with the device, the port and how long; then only after 2, 4, 8 ... silences (at least
// every max quiet) with the count; the reopens between at debug; the first frame after them once at info. The
// health counters count every silence, and the reopen cycle is unchanged. SilenceLog alone, then the driver on a
// fake port and a FakeClock.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "drivers/gypsy/driver.hpp"
#include "drivers/gypsy/silence_log.hpp"
#include "drivers/transport/fake.hpp"
#include "log_capture.hpp"

namespace graspd::drivers::gypsy {
namespace {

constexpr core::Nanos kMs = core::kNsPerMs;
constexpr core::Nanos kSec = core::kNsPerSec;

TEST(GypsySilenceLog, TheFirstSilenceSaysHowLongSinceTheLastFrame) {
  SilenceLog log;
  const auto line = log.silent(10 * kSec, 10 * kSec + 260 * kMs);
  ASSERT_TRUE(line);
  EXPECT_EQ(line->rfind("no frames for 0.3 s", 0), 0u) << *line;
  EXPECT_EQ(log.silences(), 1u);
}

TEST(GypsySilenceLog, RepeatsAreLoggedAfterPowersOfTwoSilencesWithTheCountAndTheTime) {
  SilenceLog log;
  std::vector<std::uint64_t> logged_at;
  std::vector<std::string> lines;
  for (std::uint64_t i = 1; i <= 100; ++i) {
    // A silence every 2.4 s (2 s of silence, then the reopen), the first 0.26 s after the last frame at 0.
    const core::Nanos now = 260 * kMs + static_cast<core::Nanos>(i - 1) * 2400 * kMs;
    if (auto line = log.silent(now - 260 * kMs, now)) {
      logged_at.push_back(i);
      lines.push_back(*line);
    }
  }
  EXPECT_EQ(logged_at, (std::vector<std::uint64_t>{1, 2, 4, 8, 16, 32, 64}));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[3], "still no frames: 8 silences in 17.1 s");  // the 8th at 0.26 + 7 * 2.4 s
  EXPECT_EQ(log.silences(), 100u);
}

TEST(GypsySilenceLog, ARepeatIsLoggedAtLeastOnceEveryMaxQuiet) {
  SilenceLog log(60 * kSec);
  int lines = 0;
  // 1000 silences 2.4 s apart (40 min): powers of two give 10 lines; one at least every minute adds the rest.
  for (int i = 0; i < 1000; ++i) {
    const core::Nanos now = static_cast<core::Nanos>(i) * 2400 * kMs + 250 * kMs;
    lines += log.silent(0, now) ? 1 : 0;
  }
  EXPECT_GE(lines, 2400 / 60);
  EXPECT_LE(lines, 2400 / 60 + 11);
}

TEST(GypsySilenceLog, TheFirstFrameAfterASilenceIsLoggedOnceWithHowLong) {
  SilenceLog log;
  EXPECT_FALSE(log.frame(1 * kSec)) << "frames with no silence before them: nothing to say";
  (void)log.silent(1 * kSec, 1250 * kMs);
  (void)log.silent(1 * kSec, 3650 * kMs);
  (void)log.silent(1 * kSec, 6050 * kMs);
  const auto line = log.frame(7500 * kMs);
  ASSERT_TRUE(line);
  EXPECT_EQ(*line, "frames again after 6.5 s of silence (3 silences)");
  EXPECT_FALSE(log.frame(7510 * kMs));
  EXPECT_EQ(log.silences(), 0u);
  const auto again = log.silent(8 * kSec, 8260 * kMs);  // a new silence starts with a first line again
  ASSERT_TRUE(again);
  EXPECT_EQ(again->rfind("no frames for 0.3 s", 0), 0u) << *again;
}

// Lends a FakeByteTransport to the driver (which owns what its opener returns).
class Borrowed final : public transport::ByteTransport {
 public:
  explicit Borrowed(transport::FakeByteTransport& inner) : inner_(inner) {}
  const std::string& name() const override { return inner_.name(); }
  transport::IoResult read_some(std::span<std::uint8_t> into, core::Nanos t) override {
    return inner_.read_some(into, t);
  }
  transport::IoResult write_all(std::span<const std::uint8_t> b) override { return inner_.write_all(b); }
  void discard_input() override { inner_.discard_input(); }

 private:
  transport::FakeByteTransport& inner_;
};

// The exoskeleton "exo" on a fake /dev/ttyFAKE0 that stays open: nothing arrives unless pushed. The daemon's
// backoff (100 ms doubling to 400 ms), so a silence comes about every 2.4 s of fake time.
struct SilentRig {
  core::FakeClock clock{1'000 * kSec};
  transport::FakeByteTransport fake{clock, "/dev/ttyFAKE0"};
  int opens = 0;
  std::unique_ptr<Driver> driver;

  SilentRig() {
    DriverConfig c;
    c.flush_on_open = false;
    c.backoff_max_ns = 400 * kMs;
    driver = Driver::serial(
        "exo",
        [this]() -> core::Result<std::unique_ptr<transport::ByteTransport>> {
          ++opens;
          return std::unique_ptr<transport::ByteTransport>(std::make_unique<Borrowed>(fake));
        },
        c, clock, [this](core::Nanos ns) { clock.advance(ns); });
  }
  void push(std::uint16_t counter) {
    Frame f;
    f.counter = counter;
    f.channel_count = 7;
    fake.push_bytes(encode_serial(f));
  }
  void run(core::Nanos ns) { driver->run_for(ns, {}); }
};

// The most lines a run of n silences may log: the 1st, 2nd, 4th, 8th ...
std::size_t most_lines(std::uint64_t n) {
  return static_cast<std::size_t>(std::floor(std::log2(static_cast<double>(n)))) + 1;
}

TEST(GypsyDriverSilence, AnOpenPortWithNoFramesIsLoggedRarelyAndEverySilenceCounted) {
  graspd::testing::LogCapture log;
  SilentRig rig;
  rig.run(60 * kSec);
  const Health& h = rig.driver->health();
  ASSERT_GE(h.silences, 20u) << "a silence about every 2.4 s";
  EXPECT_EQ(h.silences_since_frame, h.silences);
  EXPECT_GE(rig.opens, 20) << "the port is still reopened after each 2 s of silence";
  EXPECT_GE(h.reconnects, 19u);
  const auto warns = log.lines_with("warning: ");
  ASSERT_GE(warns.size(), 2u) << log.text();
  EXPECT_EQ(warns.size(), most_lines(h.silences)) << log.text();
  EXPECT_EQ(warns[0].rfind("warning: gypsy exo (/dev/ttyFAKE0): no frames for 0.3 s", 0), 0u) << warns[0];
  EXPECT_EQ(warns[1].rfind("warning: gypsy exo (/dev/ttyFAKE0): still no frames: 2 silences in ", 0), 0u) << warns[1];
  EXPECT_EQ(log.lines_with("info: ").size(), 1u) << "only the first open; the reopens are at debug:\n" << log.text();
}

TEST(GypsyDriverSilence, TheFirstFrameAfterTheSilencesIsLoggedOnceAtInfo) {
  graspd::testing::LogCapture log;
  SilentRig rig;
  rig.push(1);
  rig.run(10 * kMs);
  rig.run(10 * kSec);
  const std::uint64_t silences = rig.driver->health().silences;
  ASSERT_GE(silences, 3u);
  rig.push(2);
  rig.push(3);
  rig.run(50 * kMs);
  EXPECT_EQ(rig.driver->health().state, LinkState::streaming);
  EXPECT_EQ(rig.driver->health().silences_since_frame, 0u);
  EXPECT_EQ(rig.driver->health().frames, 3u);
  const auto back = log.lines_with("frames again");
  ASSERT_EQ(back.size(), 1u) << log.text();
  EXPECT_EQ(back[0].rfind("info: gypsy exo (/dev/ttyFAKE0): frames again after 10.", 0), 0u) << back[0];
  EXPECT_NE(back[0].find("(" + std::to_string(silences) + " silences)"), std::string::npos) << back[0];
  EXPECT_TRUE(log.lines_with("reconnected").empty()) << "a reopen in a silence is no reconnect line:\n" << log.text();
}

TEST(GypsyDriverSilence, TheReopensInASilenceAreAtDebug) {
  graspd::testing::LogCapture log(spdlog::level::debug);
  SilentRig rig;
  rig.run(5 * kSec);
  EXPECT_GE(log.lines_with("debug: gypsy exo: silent for 20").size(), 2u) << log.text();
  EXPECT_GE(log.lines_with("debug: gypsy exo (/dev/ttyFAKE0): reopened after ").size(), 2u) << log.text();
}

}  // namespace
}  // namespace graspd::drivers::gypsy
