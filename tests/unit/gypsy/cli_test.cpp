// Tests of graspctl's gypsy commands from the outside: `emulate gypsy` on a pty read by `decode --port`, the
// candump output decoded with `decode --can`, capture files, and errors that name the file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

const std::string kGraspctl = std::string(GRASPD_BINARY_DIR) + "/tools/graspctl/graspctl";
// Per-test scratch prefix (ctest may run these tests in parallel).
std::string tmp() {
  return std::string(GRASPD_BINARY_DIR) + "/gypsy_cli_" +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

struct CmdResult {
  int rc = -1;
  std::vector<std::string> out;  // stdout lines
  std::string err;
};

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> v;
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

// Runs a shell command with stdout and stderr to files (bounded by `timeout` in the command itself).
CmdResult run(const std::string& args) {
  const std::string out = tmp() + ".out", err = tmp() + ".err";
  const std::string cmd = "timeout 20 " + kGraspctl + " " + args + " >" + out + " 2>" + err;
  CmdResult r;
  const int status = std::system(cmd.c_str());
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = lines_of(out);
  std::ifstream e(err);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line)) if (!line.empty()) last = line;
  return last;
}

TEST(GraspctlGypsy, EmulatorOnAPtyIsReadByTheLiveDriver) {
  const std::string emu_out = tmp() + ".emu";
  std::remove(emu_out.c_str());  // a previous run's file would name a pty that no longer exists
  // The emulator runs in the background; its first stdout line is the pty's slave path.
  ASSERT_EQ(std::system(("timeout 20 " + kGraspctl + " emulate gypsy --pty --channels 7 --seconds 3 >" + emu_out +
                         " 2>/dev/null &").c_str()), 0);
  std::string slave;
  for (int i = 0; i < 200 && slave.empty(); ++i) {  // up to 10 s for the process to start
    const auto l = lines_of(emu_out);
    if (!l.empty()) slave = l[0];
    else usleep(50'000);
  }
  ASSERT_EQ(slave.rfind("/dev/pts/", 0), 0u) << "first line: " << slave;
  const CmdResult r = run("decode --device gypsy --port " + slave + " --seconds 1");
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_GT(r.out.size(), 60u) << r.err;  // ~120 in one second; a loaded machine may start late
  EXPECT_NE(r.out[0].find("\"channels\":["), std::string::npos);
  EXPECT_NE(r.out[0].find("\"host_ns\":"), std::string::npos);
  EXPECT_NE(last_line(r.err).find("\"gaps\":0"), std::string::npos) << r.err;
  EXPECT_NE(last_line(r.err).find("\"bad_frames\":0"), std::string::npos) << r.err;
}

TEST(GraspctlGypsy, CandumpOutputDecodesToEveryFrame) {
  const std::string log = tmp() + ".candump";
  const CmdResult e = run("emulate gypsy --candump " + log + " --channels 7 --seconds 1 --start-counter 65530");
  ASSERT_EQ(e.rc, 0) << e.err;
  const CmdResult d = run("decode --device gypsy --can --can-channels 7 " + log);
  ASSERT_EQ(d.rc, 0) << d.err;
  ASSERT_EQ(d.out.size(), 120u);
  EXPECT_EQ(d.out[0].rfind("{\"counter\":65530,", 0), 0u) << d.out[0];
  EXPECT_EQ(d.out[6].rfind("{\"counter\":0,", 0), 0u) << d.out[6];
  EXPECT_EQ(last_line(d.err), "{\"frames\":120,\"discarded_bytes\":0,\"bad_frames\":0,\"gaps\":0}");
}

TEST(GraspctlGypsy, DecodesAReplayCaseCaptureWithItsCounts) {
  const CmdResult d = run("decode --device gypsy " + std::string(GRASPD_SOURCE_DIR) +
                    "/tests/replay/gypsy/cases/crc_failure.cap");
  ASSERT_EQ(d.rc, 0) << d.err;
  EXPECT_EQ(d.out.size(), 29u);
  EXPECT_EQ(last_line(d.err), "{\"frames\":29,\"discarded_bytes\":23,\"bad_frames\":1,\"gaps\":1}");
  EXPECT_NE(d.out[0].find("\"gyro\":null"), std::string::npos);
}

TEST(GraspctlGypsy, ACaptureOfAnotherDeviceIsRefusedNamingTheFile) {
  const std::string cap = std::string(GRASPD_SOURCE_DIR) + "/tests/replay/gypsy/cases/pair_cyberglove.cap";
  const CmdResult d = run("decode --device gypsy " + cap);
  EXPECT_EQ(d.rc, 1);
  EXPECT_NE(d.err.find(cap), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("cyberglove"), std::string::npos) << d.err;
}

TEST(GraspctlGypsy, AMissingFileIsAnErrorNamingIt) {
  const CmdResult d = run("decode --device gypsy /nonexistent/exo.cap");
  EXPECT_EQ(d.rc, 1);
  EXPECT_NE(d.err.find("/nonexistent/exo.cap"), std::string::npos) << d.err;
}

TEST(GraspctlGypsy, EmulateNeedsAnOutput) {
  const CmdResult e = run("emulate gypsy --seconds 1");
  EXPECT_NE(e.rc, 0);
  EXPECT_NE(e.err.find("--pty"), std::string::npos) << e.err;
}

}  // namespace
