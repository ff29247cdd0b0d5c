// graspctl as a lab runs it, wrong: live commands on a port or CAN interface that never opens exit non-zero with
// a message naming it, and a --log-level that is not a level is refused with the levels listed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <string>

#include "tests/support/read_text.hpp"
#include "tests/support/run_command.hpp"

namespace graspd::e2e {
namespace {

struct Result {
  int rc = -1;
  std::string out, err;
};

// Runs graspctl with args (a shell word list), stderr to a file of this process's own.
Result graspctl(const std::string& args) {
  const std::string err_path = std::string(GRASPD_BINARY_DIR) + "/cli-e2e-" + std::to_string(::getpid()) + ".err";
  const auto c = graspd::testing::run_command(std::string(GRASPCTL_PATH) + " " + args + " 2>" + err_path);
  Result r{c.exit_code(), c.out, graspd::testing::read_text(err_path)};
  std::remove(err_path.c_str());
  return r;
}

const std::string kNoPort = "/dev/graspd-cli-test-no-such-port";

TEST(CliLiveErrors, GypsyDecodeOnAPortThatNeverOpensExitsOneNamingThePort) {
  const Result r = graspctl("decode --device gypsy --port " + kNoPort + " --seconds 0.3");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("graspctl decode: gypsy: " + kNoPort + ": open: No such file or directory (never opened, "),
            std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("open: " + kNoPort), std::string::npos) << "the driver's retries say port and step once: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(CliLiveErrors, GypsyCanDecodeOnAnInterfaceThatNeverOpensExitsOneNamingIt) {
  const Result r = graspctl("decode --device gypsy --can --port gcan9 --seconds 0.3");
  EXPECT_EQ(r.rc, 1) << r.err;
  // No SocketCAN in this kernel (socket fails) or no such interface (if_nametoindex): either names gcan9.
  EXPECT_NE(r.err.find("graspctl decode: gypsy: gcan9: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(never opened, "), std::string::npos) << r.err;
}

TEST(CliLiveErrors, CybergloveLiveCommandsOnAPortThatNeverOpensExitOneNamingThePort) {
  for (const std::string& cmd : {"decode --device cyberglove --port " + kNoPort + " --seconds 0.3",
                                "monitor --device cyberglove --port " + kNoPort + " --seconds 0.3",
                                "capture --device cyberglove --port " + kNoPort + " --seconds 0.3 -o " +
                                    std::string(GRASPD_BINARY_DIR) + "/cli-e2e-never.cap"}) {
    const Result r = graspctl(cmd);
    EXPECT_EQ(r.rc, 1) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find(kNoPort + ": open: No such file or directory"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.find(kNoPort), r.err.rfind(kNoPort)) << cmd << " names the port once: " << r.err;
  }
  // decode says it once: the command, the device, then the transport's port, step and reason.
  const Result d = graspctl("decode --device cyberglove --port " + kNoPort + " --seconds 0.3");
  EXPECT_NE(d.err.find("graspctl: decode: cyberglove: " + kNoPort + ": open: No such file or directory"),
            std::string::npos) << d.err;
}

TEST(CliOptions, ALogLevelThatIsNotALevelIsRefusedListingTheLevels) {
  const Result r = graspctl("--log-level bogus decode --device gypsy /dev/null");
  EXPECT_NE(r.rc, 0) << r.err;
  EXPECT_NE(r.err.find("--log-level"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bogus"), std::string::npos) << r.err;
  for (const char* level : {"trace", "debug", "info", "warn", "error", "critical", "off"}) {
    EXPECT_NE(r.err.find(level), std::string::npos) << level << " listed: " << r.err;
  }
  EXPECT_EQ(graspctl("--log-level error decode --device gypsy /dev/null").rc, 0) << "a real level is taken";
}

}  // namespace
}  // namespace graspd::e2e
