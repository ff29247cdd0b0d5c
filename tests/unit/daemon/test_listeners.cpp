// The Unix listener's group: a listen.unix.group that does not exist is said once — by config_warnings at warn
// (graspd logs those at start) for a group the configuration names, by the listener at info for the default
// group, which a development machine normally lacks — and the socket keeps the process's group.
#include <gtest/gtest.h>

#include <grp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "daemon/config.hpp"
#include "daemon/interfaces.hpp"
#include "daemon/server.hpp"
#include "tests/unit/drivers/log_capture.hpp"

namespace graspd::daemon {
namespace {

bool group_exists(const std::string& name) { return ::getgrnam(name.c_str()) != nullptr; }

class UnixListenerGroup : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir[] = "/tmp/graspd-listeners-test-XXXXXX";
    ASSERT_NE(::mkdtemp(dir), nullptr);
    dir_ = dir;
    config_.unix_listener.path = dir_ + "/graspd.sock";
    config_.tcp_listener.enabled = false;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // What graspd does at start with this configuration, as far as the group goes: config_warnings at warn, then
  // the listeners. Returns the log.
  std::string start_as_graspd() {
    graspd::testing::LogCapture log;
    for (const auto& w : config_warnings(config_)) spdlog::warn("{}", w);
    NoPipelineControlHandler control;
    ServerOptions options;
    options.socket_activation = false;
    Server server(config_, control, options);
    const auto s = server.start();
    EXPECT_TRUE(s) << s.error().message;
    struct stat st {};
    EXPECT_EQ(::lstat(config_.unix_listener.path.c_str(), &st), 0) << "the socket is there";
    EXPECT_EQ(st.st_gid, ::getgid()) << "it keeps the process's group";
    return log.text();
  }
  static std::size_t lines_naming(const std::string& log, const std::string& group) {
    std::size_t n = 0;
    for (auto at = log.find("'" + group + "'"); at != std::string::npos; at = log.find("'" + group + "'", at + 1)) ++n;
    return n;
  }

  std::string dir_;
  Config config_;
};

TEST_F(UnixListenerGroup, AConfiguredGroupThatDoesNotExistIsOneWarningLine) {
  const std::string group = "nosuchgroup-graspd-test";
  ASSERT_FALSE(group_exists(group));
  config_.unix_listener.group = group;
  const std::string log = start_as_graspd();
  EXPECT_EQ(lines_naming(log, group), 1u) << log;
  EXPECT_NE(log.find("warning: listen.unix.group: there is no group '" + group + "'"), std::string::npos) << log;
}

TEST_F(UnixListenerGroup, TheDefaultGroupMissingIsOneInfoLine) {
  const std::string group = UnixListenerConfig{}.group;
  if (group_exists(group)) GTEST_SKIP() << "this host has a '" << group << "' group";
  const std::string log = start_as_graspd();
  EXPECT_EQ(lines_naming(log, group), 1u) << log;
  EXPECT_NE(log.find("info: listen.unix.group: no group '" + group + "' on this host"), std::string::npos) << log;
}

}  // namespace
}  // namespace graspd::daemon
