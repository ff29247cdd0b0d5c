// systemd glue: sd_notify datagrams arrive as sent (path and abstract sockets), the watchdog interval follows
// $WATCHDOG_USEC/$WATCHDOG_PID, and socket activation takes fds from 3 only when $LISTEN_PID is ours.
#include <gtest/gtest.h>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "daemon/systemd_glue.hpp"

namespace graspd::daemon {
namespace {

class NotifyListener {
 public:
  explicit NotifyListener(const std::string& name) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, name.data(), name.size());
    if (name[0] == '@') a.sun_path[0] = '\0';
    EXPECT_EQ(bind(fd_, reinterpret_cast<sockaddr*>(&a), static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size())), 0)
        << std::strerror(errno);
  }
  ~NotifyListener() { close(fd_); }
  std::string receive() {
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, 2000) != 1) return "(nothing within 2 s)";
    char buf[4096];
    const auto n = recv(fd_, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  }

 private:
  int fd_ = -1;
};

TEST(SdNotify, WithoutNotifySocketNothingIsSent) {
  unsetenv("NOTIFY_SOCKET");
  auto r = sd_notify("READY=1");
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->sent);
}

TEST(SdNotify, DatagramReachesAPathSocket) {
  char dir[] = "/tmp/graspd-notify-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string path = std::string(dir) + "/notify";
  NotifyListener l(path);
  setenv("NOTIFY_SOCKET", path.c_str(), 1);
  auto r = sd_notify("READY=1\nSTATUS=serving");
  unsetenv("NOTIFY_SOCKET");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->sent);
  EXPECT_EQ(l.receive(), "READY=1\nSTATUS=serving");
  unlink(path.c_str());
  rmdir(dir);
}

TEST(SdNotify, DatagramReachesAnAbstractSocket) {
  const std::string name = "@graspd-test-notify-" + std::to_string(getpid());
  NotifyListener l(name);
  setenv("NOTIFY_SOCKET", name.c_str(), 1);
  auto r = sd_notify("WATCHDOG=1");
  unsetenv("NOTIFY_SOCKET");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(l.receive(), "WATCHDOG=1");
}

TEST(SdNotify, MissingSocketIsAnErrorNamingIt) {
  setenv("NOTIFY_SOCKET", "/nonexistent/notify", 1);
  auto r = sd_notify("READY=1");
  unsetenv("NOTIFY_SOCKET");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("/nonexistent/notify"), std::string::npos);
}

TEST(Watchdog, IntervalFollowsTheEnvironment) {
  unsetenv("WATCHDOG_PID");
  setenv("WATCHDOG_USEC", "3000000", 1);
  ASSERT_TRUE(watchdog_interval_ns().has_value());
  EXPECT_EQ(*watchdog_interval_ns(), 3'000'000'000);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
  EXPECT_FALSE(watchdog_interval_ns().has_value()) << "another process's watchdog";
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  EXPECT_TRUE(watchdog_interval_ns().has_value());
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
  EXPECT_FALSE(watchdog_interval_ns().has_value());
}

// Runs `body` in a child process whose fd 3 is a listening Unix socket; returns the child's exit status.
template <class F>
int in_child_with_fd3(const std::string& path, F body) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int s = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(s, 4) != 0) _exit(90);
    if (dup2(s, 3) != 3) _exit(91);
    _exit(body());
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 99;
}

TEST(SocketActivation, TakesFd3WhenListenPidIsOurs) {
  const std::string path = "/tmp/graspd-act-" + std::to_string(getpid()) + ".sock";
  const int rc = in_child_with_fd3(path, [&] {
    setenv("LISTEN_PID", std::to_string(getpid()).c_str(), 1);
    setenv("LISTEN_FDS", "1", 1);
    setenv("LISTEN_FDNAMES", "graspd", 1);
    auto r = take_activated_sockets();
    if (!r) return 10;
    if (r->size() != 1) return 11;
    if ((*r)[0].fd != 3 || (*r)[0].family != AF_UNIX) return 12;
    if ((*r)[0].name != "graspd" || (*r)[0].address != path) return 13;
    if (std::getenv("LISTEN_FDS") != nullptr) return 14;  // not inherited by children
    return 0;
  });
  unlink(path.c_str());
  EXPECT_EQ(rc, 0);
}

TEST(SocketActivation, IgnoresSocketsMeantForAnotherProcess) {
  const std::string path = "/tmp/graspd-act2-" + std::to_string(getpid()) + ".sock";
  const int rc = in_child_with_fd3(path, [&] {
    setenv("LISTEN_PID", std::to_string(getpid() + 1).c_str(), 1);
    setenv("LISTEN_FDS", "1", 1);
    auto r = take_activated_sockets();
    return r && r->empty() ? 0 : 20;
  });
  unlink(path.c_str());
  EXPECT_EQ(rc, 0);
}

TEST(SocketActivation, RefusesAFdThatIsNotAListeningSocket) {
  const std::string path = "/tmp/graspd-act3-" + std::to_string(getpid()) + ".sock";
  const int rc = in_child_with_fd3(path, [&] {
    setenv("LISTEN_PID", std::to_string(getpid()).c_str(), 1);
    setenv("LISTEN_FDS", "2", 1);  // fd 4 is not a socket (or not open)
    close(4);
    auto r = take_activated_sockets();
    return !r && r.error().message.find("fd 4") != std::string::npos ? 0 : 30;
  });
  unlink(path.c_str());
  EXPECT_EQ(rc, 0);
}

}  // namespace
}  // namespace graspd::daemon
