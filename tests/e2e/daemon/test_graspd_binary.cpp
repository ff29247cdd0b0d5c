// The graspd executable: --check-config, config errors naming the key, READY/STOPPING over $NOTIFY_SOCKET,
// SIGTERM, and systemd socket activation through systemd-socket-activate (fds from 3, $LISTEN_FDS).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "test_client.hpp"
#include "tests/support/read_text.hpp"

namespace graspd::daemon::testing {
namespace {

using graspd::testing::read_text;
namespace v1 = graspd::v1;

struct Child {
  pid_t pid = -1;
  // Waits up to `within` for the exit; returns the exit code, or -1 on timeout (after which it is killed).
  int wait(std::chrono::milliseconds within = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + within;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      usleep(2000);
    }
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    return -1;
  }
};

// Starts argv with extra environment entries, stdout+stderr to `log`.
Child spawn(const std::vector<std::string>& argv, const std::vector<std::string>& env, const std::string& log) {
  Child c;
  c.pid = fork();
  if (c.pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return c;
}

class GraspdBinary : public ::testing::Test {
 protected:
  void SetUp() override {
    char d[] = "/tmp/graspd-e2e-XXXXXX";
    ASSERT_NE(mkdtemp(d), nullptr);
    dir_ = d;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  int notify_socket(const std::string& path) {
    const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
    EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    return fd;
  }
  static std::string receive(int fd, int timeout_ms = 5000) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) != 1) return "";
    char buf[4096];
    const auto n = recv(fd, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  }
  std::string dir_;
};

TEST_F(GraspdBinary, CheckConfigPrintsTheDocumentedExample) {
  auto c = spawn({GRASPD_EXE, "--config", GRASPD_SOURCE_DIR "/daemon/graspd.toml.example", "--check-config"}, {}, dir_ + "/out");
  EXPECT_EQ(c.wait(), 0);
  const auto out = read_text(dir_ + "/out");
  EXPECT_NE(out.find("device glove (cyberglove) = /dev/graspd/cyberglove"), std::string::npos) << out;
  EXPECT_NE(out.find("listen.tcp = 127.0.0.1:7390"), std::string::npos) << out;
}

TEST_F(GraspdBinary, BadConfigExitsTwoNamingTheKey) {
  const auto cfg = write("bad.toml", "[queue]\npolicy = \"sometimes\"\n");
  auto c = spawn({GRASPD_EXE, "--config", cfg}, {}, dir_ + "/out");
  EXPECT_EQ(c.wait(), 2);
  EXPECT_NE(read_text(dir_ + "/out").find("queue.policy"), std::string::npos) << read_text(dir_ + "/out");
}

TEST_F(GraspdBinary, NotifiesReadyServesHelloAndStopsOnSigterm) {
  const auto sock = dir_ + "/graspd.sock";
  const auto cfg = write("graspd.toml", "[listen.unix]\npath = \"" + sock + "\"\ngroup = \"\"\n[listen.tcp]\nport = 0\n");
  const int notify = notify_socket(dir_ + "/notify");
  auto c = spawn({GRASPD_EXE, "--config", cfg}, {"NOTIFY_SOCKET=" + dir_ + "/notify"}, dir_ + "/log");
  const auto ready = receive(notify);
  ASSERT_NE(ready.find("READY=1"), std::string::npos) << ready << "\n" << read_text(dir_ + "/log");
  EXPECT_NE(ready.find("STATUS=serving on unix:" + sock), std::string::npos) << ready;
  auto client = TestClient::unix_socket(sock);
  v1::ServerMessage m;
  ASSERT_EQ(client.read(m), ReadStatus::message);
  EXPECT_TRUE(m.has_hello());
  kill(c.pid, SIGTERM);
  EXPECT_EQ(receive(notify), "STOPPING=1");
  EXPECT_EQ(c.wait(), 0) << read_text(dir_ + "/log");
  EXPECT_FALSE(std::filesystem::exists(sock)) << "the socket file is removed on exit";
  close(notify);
}

TEST_F(GraspdBinary, SendsWatchdogPingsWhenAsked) {
  const auto cfg = write("graspd.toml", "[listen.unix]\npath = \"" + dir_ + "/g.sock\"\ngroup = \"\"\n[listen.tcp]\nenabled = false\n");
  const int notify = notify_socket(dir_ + "/notify");
  auto c = spawn({GRASPD_EXE, "--config", cfg}, {"NOTIFY_SOCKET=" + dir_ + "/notify", "WATCHDOG_USEC=200000"}, dir_ + "/log");
  int pings = 0;
  for (int i = 0; i < 10 && pings < 2; ++i) {
    if (receive(notify, 2000).find("WATCHDOG=1") != std::string::npos) ++pings;
  }
  EXPECT_GE(pings, 2) << read_text(dir_ + "/log");
  kill(c.pid, SIGTERM);
  EXPECT_EQ(c.wait(), 0);
  close(notify);
}

TEST_F(GraspdBinary, ServesTheSocketSystemdPasses) {
  const char* activate = "/usr/bin/systemd-socket-activate";
  if (access(activate, X_OK) != 0) GTEST_SKIP() << activate << " is missing (Debian's systemd package)";
  const auto sock = dir_ + "/activated.sock";
  // Both listeners off: graspd can only serve the socket it is handed.
  const auto cfg = write("graspd.toml", "[listen.unix]\nenabled = false\n[listen.tcp]\nenabled = false\n");
  auto c = spawn({activate, "-l", sock, "--fdname=graspd", GRASPD_EXE, "--config", cfg}, {}, dir_ + "/log");
  bool listening = false;
  for (int i = 0; i < 500 && !listening; ++i) {
    listening = std::filesystem::exists(sock);
    if (!listening) usleep(10000);
  }
  ASSERT_TRUE(listening) << read_text(dir_ + "/log");
  auto client = TestClient::unix_socket(sock);
  ASSERT_TRUE(client.connected());
  v1::ServerMessage m;
  ASSERT_EQ(client.read(m), ReadStatus::message) << read_text(dir_ + "/log");
  EXPECT_TRUE(m.has_hello());
  EXPECT_TRUE(m.hello().control_allowed()) << "a Unix socket from systemd allows control";
  kill(c.pid, SIGTERM);
  EXPECT_EQ(c.wait(), 0) << read_text(dir_ + "/log");
  EXPECT_NE(read_text(dir_ + "/log").find("from systemd, fd 3"), std::string::npos) << read_text(dir_ + "/log");
}

TEST_F(GraspdBinary, CheckConfigWarnsThatTheExamplesDevicesWillNotBeOpenedWithoutASubject) {
  auto c = spawn({GRASPD_EXE, "--config", GRASPD_SOURCE_DIR "/daemon/graspd.toml.example", "--check-config"}, {}, dir_ + "/out");
  EXPECT_EQ(c.wait(), 0);
  const auto out = read_text(dir_ + "/out");
  EXPECT_NE(out.find("warning: files.subject is not set"), std::string::npos) << out;
  EXPECT_NE(out.find("'glove' (/dev/graspd/cyberglove), 'exo' (/dev/graspd/exo) will not be opened"), std::string::npos) << out;
}

// --check-config reads the files the configuration names as a start would: a good subject and tree are listed as
// checked, a damaged tree and a missing subject are errors naming the key (exit 2), and a clips_dir graspd cannot
// write in is a warning naming the key.
TEST_F(GraspdBinary, CheckConfigReadsTheSubjectTheTreeAndTheClipsDir) {
  const std::string subject = GRASPD_SOURCE_DIR "/tests/fixtures/subjects/S01.toml";
  const std::string tree = dir_ + "/t.gmt";
  {
    auto b = spawn({GRASPCTL_EXE, "tree", "build", "--tags", GRASPD_SOURCE_DIR "/tests/fixtures/matcher/tags_small.jsonl",
                    "-o", tree}, {}, dir_ + "/build");
    ASSERT_EQ(b.wait(), 0) << read_text(dir_ + "/build");
  }
  const auto good = write("good.toml", "[files]\nsubject = \"" + subject + "\"\ntree = \"" + tree +
                                           "\"\n[recorder]\nclips_dir = \"" + dir_ + "/clips\"\n");
  auto c = spawn({GRASPD_EXE, "--config", good, "--check-config"}, {}, dir_ + "/out");
  EXPECT_EQ(c.wait(), 0) << read_text(dir_ + "/out");
  std::string out = read_text(dir_ + "/out");
  EXPECT_NE(out.find("ok: files.subject " + subject + ": subject S01"), std::string::npos) << out;
  EXPECT_NE(out.find("ok: files.tree " + tree + ": "), std::string::npos) << out;
  EXPECT_EQ(out.find("recorder.clips_dir"), out.rfind("recorder.clips_dir")) << "printed once, no warning: " << out;

  // One flipped byte in the tree's bulk: the full check finds it.
  std::string bytes = read_text(tree);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
  const std::string bad_tree = write("bad.gmt", bytes);
  write("notadir", "x");
  const auto bad = write("bad.toml", "[files]\nsubject = \"" + dir_ + "/no-subject.toml\"\ntree = \"" + bad_tree +
                                         "\"\n[recorder]\nclips_dir = \"" + dir_ + "/notadir/clips\"\n");
  auto d = spawn({GRASPD_EXE, "--config", bad, "--check-config"}, {}, dir_ + "/out");
  EXPECT_EQ(d.wait(), 2) << read_text(dir_ + "/out");
  out = read_text(dir_ + "/out");
  EXPECT_NE(out.find("graspd: files.subject: " + dir_ + "/no-subject.toml"), std::string::npos) << out;
  EXPECT_NE(out.find("graspd: files.tree " + bad_tree + ": "), std::string::npos) << out;
  EXPECT_NE(out.find("recorder.clips_dir " + dir_ + "/notadir/clips: does not exist, and " + dir_ +
                     "/notadir is not a directory"), std::string::npos) << out;
}

TEST_F(GraspdBinary, AListenGroupThatDoesNotExistIsAWarningNamingTheKeyAndTheGroup) {
  const auto cfg = write("graspd.toml", "[listen.unix]\npath = \"" + dir_ + "/g.sock\"\ngroup = \"nosuchgroup\"\n");
  auto c = spawn({GRASPD_EXE, "--config", cfg, "--check-config"}, {}, dir_ + "/out");
  EXPECT_EQ(c.wait(), 0);
  const auto out = read_text(dir_ + "/out");
  EXPECT_NE(out.find("warning: listen.unix.group: there is no group 'nosuchgroup'"), std::string::npos) << out;
}

TEST_F(GraspdBinary, TheOldFilesClipsDirRefusesARelativePathNamingTheKey) {
  const auto cfg = write("graspd.toml", "[files]\nclips_dir = \"rel/dir\"\n");
  auto c = spawn({GRASPD_EXE, "--config", cfg, "--check-config"}, {}, dir_ + "/out");
  EXPECT_EQ(c.wait(), 2);
  EXPECT_NE(read_text(dir_ + "/out").find("files.clips_dir: must be an absolute path"), std::string::npos)
      << read_text(dir_ + "/out");
}

// graspd with the pipeline and both devices absent: each device's first failure is in the log at warn (path and
// reason) and few repeats follow; `graspctl status` counts the errors and shows no rate for a device that is not
// streaming; `graspctl object set` without --name says what it set.
TEST_F(GraspdBinary, AbsentDevicesAreLoggedAndGraspctlShowsNoStaleRate) {
  const auto sock = dir_ + "/g.sock";
  const auto cfg = write("graspd.toml", "[listen.unix]\npath = \"" + sock + "\"\ngroup = \"\"\n[listen.tcp]\nenabled = false\n"
                         "[files]\nsubject = \"" GRASPD_SOURCE_DIR "/tests/fixtures/subjects/S01.toml\"\n"
                         "[recorder]\nclips_dir = \"" + dir_ + "/clips\"\n"
                         "[[device]]\nname = \"glove\"\nkind = \"cyberglove\"\npath = \"" + dir_ + "/no-glove\"\n"
                         "[[device]]\nname = \"exo\"\nkind = \"gypsy\"\npath = \"" + dir_ + "/no-exo\"\n");
  auto d = spawn({GRASPD_EXE, "--config", cfg}, {}, dir_ + "/log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  const auto has = [&](const std::string& what) { return read_text(dir_ + "/log").find(what) != std::string::npos; };
  // Both devices failed at least twice (the second failure is logged too): retries every 250 ms.
  while (!(has("no-glove): still failing") && has("no-exo): still failing") && has("serving on")) &&
         std::chrono::steady_clock::now() < deadline) {
    usleep(20000);
  }
  auto st = spawn({GRASPCTL_EXE, "status", "--socket", sock}, {}, dir_ + "/status");
  EXPECT_EQ(st.wait(), 0) << read_text(dir_ + "/status");
  auto ob = spawn({GRASPCTL_EXE, "object", "set", "--center", "0.1,0.2,0.3", "--size", "0.05,0.05,0.1", "--socket", sock},
                  {}, dir_ + "/object");
  EXPECT_EQ(ob.wait(), 0) << read_text(dir_ + "/object");
  // graspd's threads carry names for top -H, ps -L and perf (daemon/thread_name.hpp).
  std::set<std::string> threads;
  for (const auto& t : std::filesystem::directory_iterator("/proc/" + std::to_string(d.pid) + "/task")) {
    std::string name = read_text((t.path() / "comm").string());
    if (!name.empty() && name.back() == '\n') name.pop_back();
    threads.insert(name);
  }
  for (const char* name : {"graspd", "dev glove", "dev exo", "rec-tick"}) {
    EXPECT_TRUE(threads.count(name)) << "no thread named '" << name << "'";
  }
  kill(d.pid, SIGTERM);
  EXPECT_EQ(d.wait(), 0);
  const auto log = read_text(dir_ + "/log");
  for (const char* name : {"glove", "exo"}) {
    const std::string dev = name;
    const std::string first =
        "warning: device " + dev + " (" + dir_ + "/no-" + dev + "): open: No such file or directory; retrying every";
    EXPECT_NE(log.find(first), std::string::npos) << log;
    std::size_t warns = 0;
    for (auto at = log.find("warning: device " + dev + " ("); at != std::string::npos; at = log.find("warning: device " + dev + " (", at + 1)) ++warns;
    EXPECT_LE(warns, 5u) << log;  // 1st, 2nd, 4th, 8th, 16th: 16 attempts take 4 s
  }
  EXPECT_EQ(log.find("next attempt in"), std::string::npos) << log;
  const auto status = read_text(dir_ + "/status");
  EXPECT_NE(status.find("device glove (cyberglove) " + dir_ + "/no-glove: offline  - Hz"), std::string::npos) << status;
  EXPECT_NE(status.find("device exo (gypsy) " + dir_ + "/no-exo: offline  - Hz"), std::string::npos) << status;
  EXPECT_EQ(status.find(" 0 errors"), std::string::npos) << "every failed attempt is an error:\n" << status;
  const auto object = read_text(dir_ + "/object");
  EXPECT_EQ(object.find("object object"), std::string::npos) << object;
  EXPECT_NE(object.find("object set (no --name: status shows it as 'object'): centre 0.1,0.2,0.3 m, size 0.05,0.05,0.1 m"),
            std::string::npos)
      << object;
}

}  // namespace
}  // namespace graspd::daemon::testing
