// Where a seccomp filter refuses io_uring (as graspd.service does without its io_uring line), BatchSend::open
// reports EPERM naming the call, and the server falls back to one send(2) per client: its subscribers still get
// every event. Runs in a forked child, since a seccomp filter cannot be taken off a process again.
#include <gtest/gtest.h>

#include <linux/filter.h>
#include <linux/seccomp.h>
#include <stddef.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <iostream>

#include "daemon/batch_send.hpp"
#include "daemon/server.hpp"
#include "server_fixture.hpp"

namespace graspd::daemon::testing {
namespace {

namespace v1 = graspd::v1;

// io_uring_setup answers EPERM; everything else is allowed.
bool refuse_io_uring() {
  sock_filter filter[] = {
      BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr)),
      BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, __NR_io_uring_setup, 0, 1),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | (EPERM & SECCOMP_RET_DATA)),
      BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
  };
  sock_fprog program{static_cast<unsigned short>(sizeof filter / sizeof filter[0]), filter};
  return ::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) == 0 && ::prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &program) == 0;
}

// The child's checks; its exit code says which failed (0 = all held).
int child_checks(const std::string& dir) {
  if (!refuse_io_uring()) return 10;
  auto refused = BatchSend::open(8);
  if (refused) return 11;
  if (refused.error().code != EPERM) return 12;
  if (refused.error().message.find("io_uring_setup") == std::string::npos) return 13;

  Config config;
  config.unix_listener.path = dir + "/graspd.sock";
  config.unix_listener.group = "";
  config.tcp_listener.enabled = false;
  config.io_uring = true;  // asked for, refused: the server must carry on with send(2)
  RecordingControlHandler handler;
  ServerOptions options;
  options.socket_activation = false;
  Server server(config, handler, options);
  if (!server.start()) return 20;
  server.start_thread();
  auto client = TestClient::unix_socket(config.unix_listener.path);
  v1::ServerMessage m;
  if (client.read(m) != ReadStatus::message || !m.has_hello()) return 21;
  if (!client.send(subscribe({v1::STREAM_PREDICTIONS}, v1::QUEUE_DROP_OLDEST, 64))) return 22;
  if (client.read(m) != ReadStatus::message || !m.has_subscribe_reply()) return 23;
  for (std::uint64_t i = 1; i <= 20; ++i) {
    v1::Prediction p;
    p.set_sequence(i);
    server.publish(p);
  }
  for (std::uint64_t i = 1; i <= 20; ++i) {
    if (client.read(m) != ReadStatus::message || !m.has_prediction() || m.prediction().sequence() != i) return 30;
  }
  if (server.batched_writes() != 0) return 31;
  server.stop();
  return 0;
}

TEST(ServerIoUringRefused, BatchSendSaysEpermAndTheServerDeliversWithSend) {
  if (!BatchSend::open(8)) GTEST_SKIP() << "io_uring is refused here already; the _send server cases cover that path";
  char dir[] = "/tmp/graspd-uring-refused-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  std::cout.flush();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) ::_exit(child_checks(dir));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << WTERMSIG(status);
  // 1x: the filter; 2x: the server would not start or serve; 30, 31: events lost, or batched although refused.
  EXPECT_EQ(WEXITSTATUS(status), 0) << "child check " << WEXITSTATUS(status) << " failed (see the codes in this file)";
}

}  // namespace
}  // namespace graspd::daemon::testing
