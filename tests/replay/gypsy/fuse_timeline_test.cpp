// `graspctl fuse --glove CAPTURE --exo CANDUMP`: one timeline for a capture (host monotonic) and a candump log.
// The exoskeleton half of the capture pair (cases/pair_gypsy.cap) is re-sent as the CAN frame set and written as
// a candump log in wall-clock time, the way `candump -l` logs it; the glove half (cases/pair_cyberglove.cap) gets
// the `# start_realtime_ns:` that `graspctl capture` writes. Fusing the two must give exactly the frames the
// capture pair gives; without the key the first records are aligned with a warning. And `graspctl capture`
// writes the key.
#include <gtest/gtest.h>

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "drivers/gypsy/codec.hpp"
#include "drivers/transport/candump.hpp"
#include "drivers/transport/capture.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/run_command.hpp"

namespace graspd::drivers::gypsy {
namespace {

namespace tp = transport;

const std::string kCases = std::string(GRASPD_SOURCE_DIR) + "/tests/replay/gypsy/cases/";
const std::string kSubject = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml";
constexpr core::Nanos kWallStart = 1'765'432'100LL * core::kNsPerSec + 123'456'000;  // µs: candump's resolution

struct FuseRun {
  int rc = -1;
  std::string out, err;
};

FuseRun fuse(const std::string& glove, const std::string& exo) {
  // One stderr file per test process: ctest runs this suite's cases side by side.
  const std::string err_path = std::string(GRASPD_BINARY_DIR) + "/fuse-timeline-" + std::to_string(::getpid()) + ".err";
  const std::string cmd = std::string(GRASPCTL_PATH) + " fuse --subject " + kSubject + " --glove " + glove +
                          " --exo " + exo + " 2>" + err_path;
  FuseRun r;
  const auto c = graspd::testing::run_command(cmd);
  r.out = c.out;
  r.rc = c.status;
  r.err = graspd::testing::read_text(err_path);
  std::remove(err_path.c_str());
  return r;
}

// pair_gypsy.cap's frames as the CAN frame set, each frame's records at its chunk's time since the capture's
// start plus `base_ns` (candump's seconds.micros).
std::string candump_of_pair(core::Nanos base_ns) {
  auto cap = tp::load_capture_or_raw(kCases + "pair_gypsy.cap");
  EXPECT_TRUE(cap.ok());
  std::string text;
  SerialDecoder dec;
  for (const tp::CaptureChunk& chunk : cap->chunks) {
    dec.feed(chunk.bytes, [&](const Frame& f, std::uint32_t) {
      for (const CanRecord& rec : encode_can(f, kDefaultCanBaseId)) {
        tp::CandumpEntry e;
        e.time_ns = base_ns + chunk.t_ns;
        e.interface = "can0";
        e.frame = tp::CanFrame{rec.id, rec.extended, rec.dlc, rec.data, e.time_ns};
        text += tp::format_candump_line(e) + "\n";
      }
    });
  }
  return text;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = std::string(GRASPD_BINARY_DIR) + "/fuse-timeline-" + name;
  std::ofstream(path) << text;
  return path;
}

// The glove half with one more header line (after `# graspd-capture 1`).
std::string glove_with(const std::string& extra_header_line) {
  std::ifstream in(kCases + "pair_cyberglove.cap");
  std::string first, rest;
  std::getline(in, first);
  std::stringstream ss;
  ss << in.rdbuf();
  return first + "\n" + extra_header_line + ss.str();
}

bool is_wall_clock_ns(core::Nanos t) { return t > 1'000'000'000'000'000'000LL; }

std::size_t lines(const std::string& s) { return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n')); }

TEST(FuseTimeline, AWallClockCandumpLinesUpWithTheCaptureThroughStartRealtime) {
  const FuseRun pair = fuse(kCases + "pair_cyberglove.cap", kCases + "pair_gypsy.cap");
  ASSERT_EQ(pair.rc, 0) << pair.err;
  ASSERT_GT(lines(pair.out), 50u);
  const std::string glove = write("glove.cap", glove_with("# start_realtime_ns: " + std::to_string(kWallStart) + "\n"));
  const std::string exo = write("exo.candump", candump_of_pair(kWallStart));
  const FuseRun can = fuse(glove, exo);
  ASSERT_EQ(can.rc, 0) << can.err;
  EXPECT_EQ(can.out, pair.out) << "the same frames at the same host times";
  EXPECT_EQ(can.err.find("warning"), std::string::npos) << can.err;
}

TEST(FuseTimeline, WithoutStartRealtimeTheFirstRecordsAreAlignedWithAWarning) {
  const std::string exo = write("exo-nokey.candump", candump_of_pair(kWallStart + 7 * core::kNsPerSec));
  const FuseRun can = fuse(kCases + "pair_cyberglove.cap", exo);
  ASSERT_EQ(can.rc, 0) << can.err;
  EXPECT_NE(can.err.find("warning: " + exo + ": candump times are wall clock but the glove capture has no "
                         "'# start_realtime_ns:'"), std::string::npos) << can.err;
  const FuseRun pair = fuse(kCases + "pair_cyberglove.cap", kCases + "pair_gypsy.cap");
  EXPECT_EQ(lines(can.out), lines(pair.out));
  EXPECT_EQ(can.out.find("\"stale\":true"), std::string::npos) << "both streams on one timeline";
}

TEST(FuseTimeline, AMonotonicCandumpFromTheEmulatorIsUsedAsItIs) {
  auto cap = tp::load_capture_or_raw(kCases + "pair_gypsy.cap");
  ASSERT_TRUE(cap.ok());
  const std::string exo = write("exo-mono.candump", candump_of_pair(*cap->header.get_int("host_start_ns")));
  const FuseRun can = fuse(kCases + "pair_cyberglove.cap", exo);
  const FuseRun pair = fuse(kCases + "pair_cyberglove.cap", kCases + "pair_gypsy.cap");
  ASSERT_EQ(can.rc, 0) << can.err;
  EXPECT_EQ(can.out, pair.out);
}

// `emulate gypsy --candump exo.candump` alone stamps its log from 0 s: no frame comes near the glove capture's
// host times, so every frame would be stale. fuse says so, naming both files' time ranges, and exits 1.
TEST(FuseTimeline, ACandumpThatNeverOverlapsTheGloveIsAWarningAndAllStaleExitsOne) {
  const std::string exo = write("exo-from-zero.candump", candump_of_pair(0));
  const FuseRun can = fuse(kCases + "pair_cyberglove.cap", exo);
  EXPECT_EQ(WIFEXITED(can.rc) ? WEXITSTATUS(can.rc) : -1, 1) << can.err;  // rc is the wait status
  EXPECT_NE(can.err.find("warning: no exoskeleton frame overlaps the glove's times: " + kCases +
                         "pair_cyberglove.cap "), std::string::npos) << can.err;
  EXPECT_NE(can.err.find(", " + exo + " 0.000.."), std::string::npos) << can.err;
  EXPECT_NE(can.err.find("every frame is stale"), std::string::npos) << can.err;
}

TEST(FuseTimeline, OverlappingLogsGiveNoOverlapWarning) {
  auto cap = tp::load_capture_or_raw(kCases + "pair_gypsy.cap");
  ASSERT_TRUE(cap.ok());
  const std::string exo = write("exo-overlap.candump", candump_of_pair(*cap->header.get_int("host_start_ns")));
  const FuseRun can = fuse(kCases + "pair_cyberglove.cap", exo);
  ASSERT_EQ(can.rc, 0) << can.err;
  EXPECT_EQ(can.err.find("overlaps"), std::string::npos) << can.err;
}

// `graspctl capture` writes both clocks at its start: host_start_ns (monotonic) and start_realtime_ns (wall).
TEST(FuseTimeline, CaptureWritesTheWallClockAtItsStart) {
  graspd::testing::Child emu(GRASPCTL_PATH, {"graspctl", "emulate", "cyberglove", "--pty"});
  ASSERT_TRUE(emu.started());
  std::string pty = emu.read_out(1, 10 * core::kNsPerSec);
  emu.close_out();
  pty = pty.substr(0, pty.find('\n'));
  const std::string path = std::string(GRASPD_BINARY_DIR) + "/fuse-timeline-capture.cap";
  std::remove(path.c_str());
  const std::string cmd = std::string(GRASPCTL_PATH) + " capture --device cyberglove --port " + pty + " -o " + path +
                          " --seconds 0.3 >/dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  emu.stop(SIGTERM, 10 * core::kNsPerSec);
  ASSERT_EQ(rc, 0) << cmd;
  timespec wall{};
  ::clock_gettime(CLOCK_REALTIME, &wall);
  const core::Nanos wall_now = static_cast<core::Nanos>(wall.tv_sec) * core::kNsPerSec + wall.tv_nsec;
  const core::Nanos mono_now = core::monotonic_now_ns();
  auto cap = tp::load_capture_or_raw(path);
  ASSERT_TRUE(cap.ok()) << cap.error().message;
  const auto host_start = cap->header.get_int("host_start_ns"), wall_start = cap->header.get_int("start_realtime_ns");
  ASSERT_TRUE(host_start && wall_start);
  // Both name the same instant: wall − monotonic is the same then as now (to NTP slew and scheduling).
  EXPECT_NEAR(static_cast<double>((*wall_start - *host_start) - (wall_now - mono_now)), 0.0, 50e6);
  EXPECT_TRUE(is_wall_clock_ns(*wall_start));
}

}  // namespace
}  // namespace graspd::drivers::gypsy
