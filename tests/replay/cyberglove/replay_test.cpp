// CyberGlove replay regression (gpsd's regress-driver): each capture is played by a ReplayPeer on a pty master
// while the real driver runs on the slave (the peer checks every byte the driver writes against the '>' lines);
// the decoded output is diffed against NAME.cap.chk. The offline decode (`graspctl decode`) is diffed against
// NAME.cap.decode.chk. GRASPD_REBUILD_EXPECTED=1 writes the expected files instead (see ../README.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/cyberglove/record_json.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/pty.hpp"
#include "drivers/transport/replay_peer.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/serial_opener.hpp"

namespace graspd::drivers::cyberglove {
namespace {

using graspd::testing::read_text;
namespace fs = std::filesystem;
namespace tr = transport;

const fs::path kDir = fs::path(GRASPD_SOURCE_DIR) / "tests/replay/cyberglove";

std::vector<std::string> capture_names() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kDir)) {
    if (e.path().extension() == ".cap") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool rebuilding() {
  const char* v = std::getenv("GRASPD_REBUILD_EXPECTED");
  return v != nullptr && std::string(v) == "1";
}

void check_or_rebuild(const fs::path& expected, const std::string& got) {
  if (rebuilding()) {
    std::ofstream(expected, std::ios::binary | std::ios::trunc) << got;
    return;
  }
  ASSERT_TRUE(fs::exists(expected)) << expected << " is missing: run tests/replay/cyberglove/rebuild.sh";
  EXPECT_EQ(read_text(expected), got) << "output differs from " << expected;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); !from.empty() && p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

struct LiveRun {
  std::string output;               // JSON lines, totals, and the start-up error if any
  std::vector<GloveSample> samples;
  tr::ReplayReport report;
};

LiveRun run_live(const tr::Capture& cap) {
  LiveRun run;
  auto pty = tr::PtyPair::open();
  EXPECT_TRUE(pty.ok()) << (pty.ok() ? "" : pty.error().message);
  if (!pty.ok()) return run;
  tr::PtyPair& link = **pty;
  const std::string slave = link.slave_path();
  tr::ReplayPeerOptions opts;
  opts.drain_ns = 300 * core::kNsPerMs;  // lets the driver read the last records before the hang-up
  tr::ReplayPeer peer(link, cap, opts);
  peer.set_close_hook([&link] { link.close(); });
  std::thread player([&] { run.report = peer.run(); });

  DriverConfig cfg;
  cfg.timestamp = cap.header.get_int("timestamp").value_or(0) != 0;
  cfg.status = cap.header.get_int("status").value_or(0) != 0;
  cfg.hires = cap.header.get_int("hires").value_or(0) != 0;
  cfg.max_reconnect_attempts = 0;  // the end of the capture is the end of the run
  Driver driver(
      graspd::testing::serial_opener(slave),
      cfg);
  std::ostringstream out;
  if (auto s = driver.start(); !s) {
    out << "error: " << replace_all(s.error().message, slave, "PTY") << "\n";
  } else {
    const core::Nanos give_up = core::monotonic_now_ns() + 20 * core::kNsPerSec;
    while (core::monotonic_now_ns() < give_up) {
      auto r = driver.next_sample(200 * core::kNsPerMs);
      if (!r) break;  // the peer hung up: gone, no reconnects
      if (*r) {
        out << record_json((*r)->record) << "\n";
        run.samples.push_back(**r);
      }
    }
  }
  out << totals_json(driver.decoder_counters()) << "\n";
  peer.request_stop();
  player.join();
  run.output = out.str();
  return run;
}

class CaptureReplay : public ::testing::TestWithParam<std::string> {};

TEST_P(CaptureReplay, DriverOverPtyWritesTheCapturedCommandsAndDecodesAsExpected) {
  const fs::path cap_path = kDir / (GetParam() + ".cap");
  auto cap = tr::parse_capture(read_text(cap_path));
  ASSERT_TRUE(cap.ok()) << cap.error().message;
  const LiveRun run = run_live(*cap);
  EXPECT_TRUE(run.report.mismatches.empty() && !run.report.timed_out_chunk && run.report.extra_bytes.empty())
      << run.report.summary();
  EXPECT_EQ(run.report.chunks_done, run.report.chunks_total) << run.report.summary();
  for (const auto& s : run.samples) {
    for (auto v : s.record.values()) EXPECT_NE(v, 0);
  }
  if (GetParam() == "tick_wrap") {  // device time keeps increasing, 10 ms a record, across the 32-bit wrap
    ASSERT_GE(run.samples.size(), 2u);
    for (std::size_t i = 1; i < run.samples.size(); ++i) {
      EXPECT_EQ(*run.samples[i].device_ns - *run.samples[i - 1].device_ns, 10 * core::kNsPerMs);
    }
  }
  check_or_rebuild(kDir / (GetParam() + ".cap.chk"), run.output);
}

TEST_P(CaptureReplay, OfflineDecodeMatchesExpected) {
  const fs::path graspctl = fs::path(GRASPD_BINARY_DIR) / "tools/graspctl/graspctl";
  if (!fs::exists(graspctl)) GTEST_SKIP() << graspctl << " is not built";
  const std::string cmd = graspctl.string() + " decode --device cyberglove " + (kDir / (GetParam() + ".cap")).string() +
                          " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string got;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) got.append(buf, n);
  EXPECT_EQ(pclose(p), 0) << got;
  check_or_rebuild(kDir / (GetParam() + ".cap.decode.chk"), got);
}

INSTANTIATE_TEST_SUITE_P(cyberglove_replay, CaptureReplay, ::testing::ValuesIn(capture_names()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace graspd::drivers::cyberglove
