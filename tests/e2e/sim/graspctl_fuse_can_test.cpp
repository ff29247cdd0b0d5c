// `graspctl fuse --glove-port PTY --exo-can IFACE`: live fusion with the exoskeleton over SocketCAN. This kernel
// has no CAN, so the interface test skips (and the missing interface must be reported, naming it); its twin runs
// the same driver path through the CanTransport seam with a candump log played at its own pace
// (`--exo-can-replay`), the glove live from the simulated subject's pty.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/time.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/run_command.hpp"

namespace {

using graspd::core::Nanos;
using graspd::core::kNsPerSec;

const std::string kSubject = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml";

bool kernel_has_can() {
  const int fd = ::socket(29 /* PF_CAN */, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

std::string run(const std::string& cmd, int* rc) {  // *rc: the exit code
  auto r = graspd::testing::run_command(cmd);
  *rc = r.exit_code();
  return r.out;
}

// The simulated subject's emulators; only the glove pty is used. Bounded wait for the first line.
struct GloveEmulator {
  graspd::testing::Child child{GRASPCTL_PATH, {"graspctl", "emulate", "subject", "--subject", kSubject, "--loop"}};
  std::string glove;
  GloveEmulator() {
    const std::string text = child.read_out(1, 10 * kNsPerSec);
    child.close_out();
    if (text.rfind("glove ", 0) == 0) glove = text.substr(6, text.find('\n') - 6);
  }
  ~GloveEmulator() { child.stop(SIGTERM, 10 * kNsPerSec); }
};

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(GraspctlFuseCan, LiveOverSocketCan) {
  if (!kernel_has_can()) GTEST_SKIP() << "SocketCAN not available in this kernel (no CONFIG_CAN)";
  GloveEmulator emu;
  ASSERT_FALSE(emu.glove.empty());
  int rc = -1;
  const std::string out = run(std::string(GRASPCTL_PATH) + " fuse --subject " + kSubject + " --glove-port " +
                              emu.glove + " --exo-can vcan0 --seconds 1 2>&1", &rc);
  if (rc != 0 && out.find("vcan0") != std::string::npos) GTEST_SKIP() << "no vcan0 interface: " << out;
  EXPECT_EQ(rc, 0) << out;
}

TEST(GraspctlFuseCan, AMissingCanInterfaceIsReportedByName) {
  if (kernel_has_can()) GTEST_SKIP() << "this kernel has SocketCAN; the no-CAN path cannot be exercised here";
  int rc = -1;
  const std::string out = run(std::string(GRASPCTL_PATH) + " fuse --subject " + kSubject +
                              " --glove-port /dev/null --exo-can can0 --seconds 1 2>&1", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("--exo-can can0: "), std::string::npos) << out;
}

TEST(GraspctlFuseCan, TwinTheSameCanPathPlaysACandumpLogLive) {
  const std::string dir = std::string(GRASPD_BINARY_DIR) + "/fuse-can-twin";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  int rc = -1;
  // Two seconds of the 7-channel CAN frame set at 120 Hz (host monotonic times, as graspd's emulator writes).
  run(std::string(GRASPCTL_PATH) + " emulate gypsy --channels 7 --seconds 2 --candump " + dir + "/exo.candump", &rc);
  ASSERT_EQ(rc, 0);
  GloveEmulator emu;
  ASSERT_FALSE(emu.glove.empty());
  const std::string out = run(std::string(GRASPCTL_PATH) + " fuse --subject " + kSubject + " --glove-port " +
                              emu.glove + " --exo-can-replay " + dir + "/exo.candump --seconds 1.5 2>" + dir +
                              "/err.txt", &rc);
  ASSERT_EQ(rc, 0) << out.substr(0, 500);
  const std::size_t fresh = count(out, "\"stale\":false"), frames = count(out, "\n");
  // The glove streams at 100 Hz from about 0.3 s (its start-up) on; the arm arrives over CAN the whole time.
  EXPECT_GT(frames, 60u);
  EXPECT_GT(fresh, frames * 9 / 10) << out.substr(0, 500);
}

}  // namespace
