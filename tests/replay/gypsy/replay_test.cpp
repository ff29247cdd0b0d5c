// Replay regression of the Gypsy driver (gpsd's regress-driver idea): each capture in cases/ is played through the
// real driver — serial captures by a ReplayPeer over a pty, CAN candump logs by CandumpReplay at the transport
// seam — and the decoded samples and health are diffed against cases/<case>.expected.
// GRASPD_REBUILD_EXPECTED=1 rewrites the expected files instead (see README.md).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/gypsy/report.hpp"
#include "drivers/transport/candump.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/pty.hpp"
#include "drivers/transport/replay_peer.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/serial_opener.hpp"

namespace graspd::drivers::gypsy {
namespace {

using graspd::testing::read_text;
namespace tp = transport;

const std::string kCases = std::string(GRASPD_SOURCE_DIR) + "/tests/replay/gypsy/cases/";
constexpr core::Nanos kDeadlineNs = 20 * core::kNsPerSec;

bool rebuilding() {
  const char* v = std::getenv("GRASPD_REBUILD_EXPECTED");
  return v && std::string(v) == "1";
}

// Compares `got` with the expected file, or rewrites it when rebuilding.
void check_expected(const std::string& name, const std::string& got) {
  const std::string path = kCases + name + ".expected";
  if (rebuilding()) {
    std::ofstream(path) << got;
    std::cout << "rebuilt " << path << "\n";
    return;
  }
  const std::string want = read_text(path);
  ASSERT_FALSE(want.empty()) << path << " is missing; see tests/replay/gypsy/README.md";
  std::istringstream w(want), g(got);
  std::string wl, gl;
  for (int line = 1; std::getline(w, wl); ++line) {
    ASSERT_TRUE(std::getline(g, gl)) << path << ":" << line << ": output ended; expected " << wl;
    ASSERT_EQ(gl, wl) << path << ":" << line;
  }
  EXPECT_FALSE(std::getline(g, gl)) << path << ": extra output line: " << gl;
}

// Drives the driver until the link has been lost once (the end of the replay) and `done` is set.
void drive_to_end(Driver& driver, const std::atomic<bool>& done, std::string& out) {
  const core::Nanos deadline = core::monotonic_now_ns() + kDeadlineNs;
  auto sink = [&out](const core::ExoSample& s) { out += sample_json(s, false) + "\n"; };
  while (core::monotonic_now_ns() < deadline) {
    driver.poll_once(sink);
    if (done.load() && driver.health().state == LinkState::closed) return;
  }
  FAIL() << "replay did not end within " << kDeadlineNs / core::kNsPerSec << " s";
}

std::string replay_serial(const std::string& name) {
  auto cap = tp::load_capture_or_raw(kCases + name + ".cap");
  EXPECT_TRUE(cap.ok()) << cap.error().message;
  if (!cap) return {};
  auto pty = tp::PtyPair::open();
  EXPECT_TRUE(pty.ok()) << pty.error().message;
  if (!pty) return {};
  tp::PtyPair& link = *pty.value();
  const std::string slave = link.slave_path();
  auto driver = Driver::serial(slave, graspd::testing::serial_opener(slave));
  driver->poll_once({});  // open the slave before the peer writes (the driver flushes stale input on open)
  EXPECT_EQ(driver->health().state, LinkState::opened) << driver->health().last_error;

  tp::ReplayPeer peer(link, cap.value());
  peer.set_close_hook([&link] { link.close_when_drained(2 * core::kNsPerSec); });
  std::atomic<bool> done{false};
  tp::ReplayReport report;
  std::thread player([&] {
    report = peer.run();
    done = true;
  });
  std::string out;
  drive_to_end(*driver, done, out);
  peer.request_stop();
  player.join();
  EXPECT_TRUE(report.ok()) << report.summary();
  driver->close();
  return out + health_json(driver->health(), false) + "\n";
}

CanConfig config_from_comments(const std::string& text) {
  CanConfig cfg;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# channels:", 0) == 0) cfg.channels = std::stoi(line.substr(11));
    if (line.rfind("# base_id:", 0) == 0) cfg.base_id = static_cast<std::uint32_t>(std::stoul(line.substr(10), nullptr, 0));
  }
  return cfg;
}

std::string replay_can(const std::string& name) {
  const std::string path = kCases + name + ".candump";
  DriverConfig cfg;
  cfg.can = config_from_comments(read_text(path));
  int opens = 0;
  auto driver = Driver::can("replay:" + name, [&]() -> core::Result<std::unique_ptr<tp::CanTransport>> {
    if (opens++ > 0) return core::make_error("replay:" + name + ": the log has ended");
    auto r = tp::CandumpReplay::open_file(path);
    if (!r) return r.error();
    return std::unique_ptr<tp::CanTransport>(std::move(r.value()));
  }, cfg);
  std::atomic<bool> done{true};
  std::string out;
  driver->poll_once({});  // open
  EXPECT_EQ(driver->health().state, LinkState::opened) << driver->health().last_error;
  drive_to_end(*driver, done, out);
  return out + health_json(driver->health(), false) + "\n";
}

class GypsySerialReplay : public ::testing::TestWithParam<const char*> {};

TEST_P(GypsySerialReplay, DriverOutputMatchesTheExpectedFile) { check_expected(GetParam(), replay_serial(GetParam())); }

INSTANTIATE_TEST_SUITE_P(Cases, GypsySerialReplay,
                         ::testing::Values("clean", "garbage", "crc_failure", "cut_frame", "counter_gap",
                                           "pair_gypsy"));

TEST(GypsyCanReplay, GroupMissingCaseMatchesTheExpectedFile) {
  check_expected("can_group_missing", replay_can("can_group_missing"));
}

// The glove half of the pair: decoded offline with the CyberGlove codec (its driver has its own replay suite);
// both halves must cover the same span of the same host clock.
TEST(GypsyCapturePair, BothDevicesCoverTheSameTimeSpan) {
  auto exo = tp::load_capture_or_raw(kCases + "pair_gypsy.cap");
  auto glove = tp::load_capture_or_raw(kCases + "pair_cyberglove.cap");
  ASSERT_TRUE(exo.ok() && glove.ok());
  ASSERT_EQ(exo->header.get("host_start_ns"), glove->header.get("host_start_ns"));
  ASSERT_EQ(glove->header.get("device"), std::optional<std::string>("cyberglove"));
  cyberglove::RecordFormat fmt;
  fmt.sensors = static_cast<int>(glove->header.get_int("sensors").value_or(22));
  fmt.timestamp = glove->header.get_int("timestamp").value_or(0) == 1;
  cyberglove::Decoder dec(fmt);
  std::string out;
  for (const tp::CaptureChunk& c : glove->chunks) {
    std::span<const std::uint8_t> in(c.bytes);
    cyberglove::Event ev;
    while (!in.empty()) {
      in = in.subspan(dec.next(in, ev));
      if (ev.kind != cyberglove::EventKind::record) continue;
      out += "{\"t_ns\":" + std::to_string(c.t_ns) + ",\"ticks\":" + std::to_string(ev.record.ticks.value_or(0)) +
             ",\"raw\":[";
      for (std::size_t i = 0; i < ev.record.count; ++i) out += (i ? "," : "") + std::to_string(ev.record.raw[i]);
      out += "]}\n";
    }
  }
  EXPECT_EQ(dec.counters().records, glove->chunks.size());
  EXPECT_EQ(dec.counters().discarded_bytes, 0u);
  const core::Nanos exo_first = exo->chunks.front().t_ns, exo_last = exo->chunks.back().t_ns;
  const core::Nanos glove_first = glove->chunks.front().t_ns, glove_last = glove->chunks.back().t_ns;
  EXPECT_LE(std::abs(exo_first - glove_first), 10 * core::kNsPerMs);
  EXPECT_LE(std::abs(exo_last - glove_last), 10 * core::kNsPerMs);
  check_expected("pair_cyberglove", out);
}

}  // namespace
}  // namespace graspd::drivers::gypsy
