// `graspctl calibrate --yes` against the simulated subject holding poses on request (`graspctl emulate subject
// --poses`): the file it writes loads and carries the subject's true exoskeleton offsets and glove offset /
// flat_raw / fist_raw; a pose that is not held, or that moves, is refused with the pose and the device named.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/subject.hpp"
#include "core/time.hpp"

namespace {

using graspd::core::Nanos;
using graspd::core::kNsPerSec;

// True once the child ended (it stays waitable).
bool exited(pid_t pid) {
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) != 0 || info.si_pid != 0;
}

// A child process with its stdin, stdout and stderr on pipes.
struct Child {
  pid_t pid = -1;
  int in = -1, out = -1, err = -1;
  std::string out_text, err_text;

  static Child spawn(const std::vector<std::string>& argv) {
    int i[2], o[2], e[2];
    Child c;
    if (::pipe(i) != 0 || ::pipe(o) != 0 || ::pipe(e) != 0) return c;
    c.pid = ::fork();
    if (c.pid == 0) {
      ::dup2(i[0], 0), ::dup2(o[1], 1), ::dup2(e[1], 2);
      for (int fd : {i[0], i[1], o[0], o[1], e[0], e[1]}) ::close(fd);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(GRASPCTL_PATH, args.data());
      ::_exit(127);
    }
    ::close(i[0]), ::close(o[1]), ::close(e[1]);
    c.in = i[1], c.out = o[0], c.err = e[0];
    return c;
  }
  void send(const std::string& line) const { ASSERT_EQ(::write(in, line.data(), line.size()), ssize_t(line.size())); }
  // Reads whatever stdout / stderr hold within `wait_ms`; false once both reached end of file.
  bool pump(int wait_ms) {
    pollfd p[2] = {{out_eof ? -1 : out, POLLIN, 0}, {err_eof ? -1 : err, POLLIN, 0}};
    if (out_eof && err_eof) return false;
    if (::poll(p, 2, wait_ms) <= 0) return true;
    for (int k = 0; k < 2; ++k) {
      if (p[k].revents == 0) continue;
      char buf[1024];
      const ssize_t n = ::read(p[k].fd, buf, sizeof buf);
      if (n > 0) (k == 0 ? out_text : err_text).append(buf, static_cast<std::size_t>(n));
      else (k == 0 ? out_eof : err_eof) = true;
    }
    return !(out_eof && err_eof);
  }
  // After the process ended: the rest of its output (bounded), then the pipes closed.
  void drain_and_close() {
    const Nanos end = graspd::core::monotonic_now_ns() + 5 * kNsPerSec;
    while (pump(20) && graspd::core::monotonic_now_ns() < end) {
    }
    for (int fd : {in, out, err}) ::close(fd);
  }
  // Exit status, waiting at most timeout_ns (then SIGKILL, -1).
  int wait(Nanos timeout_ns) {
    const Nanos end = graspd::core::monotonic_now_ns() + timeout_ns;
    int status = 0;
    bool killed = false;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
      if (graspd::core::monotonic_now_ns() > end) {
        ::kill(pid, SIGKILL), ::waitpid(pid, &status, 0), killed = true;
        break;
      }
      pump(20);
    }
    drain_and_close();
    if (killed) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  bool out_eof = false, err_eof = false;
};

std::string fixture(const char* name) { return std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/" + name; }

struct Emulator {
  Child child;
  std::string glove, exo;
};

// `emulate subject --poses` on `subject`; waits (bounded) for both pty paths.
Emulator start_emulator(const std::string& subject) {
  Emulator e;
  e.child = Child::spawn({"graspctl", "emulate", "subject", "--subject", subject, "--poses"});
  const Nanos end = graspd::core::monotonic_now_ns() + 10 * kNsPerSec;
  while (std::count(e.child.out_text.begin(), e.child.out_text.end(), '\n') < 2 &&
         graspd::core::monotonic_now_ns() < end) {
    e.child.pump(50);
  }
  const std::string& t = e.child.out_text;
  if (t.rfind("glove ", 0) == 0 && t.find("\nexo ") != std::string::npos) {
    e.glove = t.substr(6, t.find('\n') - 6);
    const auto x = t.find("\nexo ") + 5;
    e.exo = t.substr(x, t.find('\n', x) - x);
  }
  return e;
}

void stop(Emulator& e) {
  ::kill(e.child.pid, SIGTERM);
  e.child.wait(10 * kNsPerSec);
}

// Runs calibrate; `on_line(line)` sees each stderr line as it arrives (to hold the pose it asks for).
Child run_calibrate(const Emulator& e, const std::string& out, const std::string& from,
                    const std::function<void(const std::string&)>& on_line, int* rc) {
  Child c = Child::spawn({"graspctl", "calibrate", "--yes", "--subject", out, "--from", from, "--glove-port", e.glove,
                          "--exo-port", e.exo, "--seconds", "0.5", "--settle", "0.4"});
  std::size_t seen = 0;
  const Nanos end = graspd::core::monotonic_now_ns() + 40 * kNsPerSec;
  while (!exited(c.pid) && graspd::core::monotonic_now_ns() < end) {
    c.pump(20);
    for (auto nl = c.err_text.find('\n', seen); nl != std::string::npos; nl = c.err_text.find('\n', seen)) {
      on_line(c.err_text.substr(seen, nl - seen));
      seen = nl + 1;
    }
  }
  *rc = c.wait(10 * kNsPerSec);
  return c;
}

// The true subject with every calibration value shifted (what a template from an earlier session looks like
// after the sensors drifted): calibrate must measure the true values back.
std::string shifted_template(const graspd::core::Subject& truth, const std::string& dir) {
  graspd::core::Subject t = truth;
  for (double& v : t.exo.offset) v += 37;
  for (auto* raw : {&t.glove.offset, &t.glove.flat_raw, &t.glove.fist_raw}) {
    for (double& v : *raw) v = std::clamp(v - 4, 1.0, 255.0);
  }
  const std::string path = dir + "/template.toml";
  std::ofstream(path) << graspd::core::format_subject(t);
  return path;
}

std::string work_dir(const char* name) {
  const std::string dir = std::string(GRASPD_BINARY_DIR) + "/calibrate-e2e-" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void expect_near_all(const std::vector<double>& got, const std::vector<double>& want, double tol, const char* key) {
  ASSERT_EQ(got.size(), want.size()) << key;
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], tol) << key << "[" << i << "]";
}

TEST(CalibrateE2e, WritesTheSimulatedSubjectsTrueOffsetsAndPosesFromScriptedPoses) {
  const std::string dir = work_dir("ok");
  auto truth = graspd::core::load_subject(fixture("S01.toml"));
  ASSERT_TRUE(truth.ok());
  const std::string from = shifted_template(*truth, dir), out = dir + "/S01-calibrated.toml";
  Emulator e = start_emulator(fixture("S01.toml"));
  ASSERT_FALSE(e.glove.empty()) << e.child.out_text << e.child.err_text;
  int rc = -1;
  const Child c = run_calibrate(e, out, from, [&](const std::string& line) {
    if (line.rfind("calibrate: flat hand: hold", 0) == 0) e.child.send("flat\n");
    if (line.rfind("calibrate: fist: make", 0) == 0) e.child.send("fist\n");
  }, &rc);
  stop(e);
  ASSERT_EQ(rc, 0) << c.err_text;
  EXPECT_NE(e.child.out_text.find("pose flat\npose fist\n"), std::string::npos) << e.child.out_text;
  auto got = graspd::core::load_subject(out);
  ASSERT_TRUE(got.ok()) << got.error().message;
  // The poses are held exactly and the devices send integers: the means are the true values (half a count is
  // the rounding of a true value that is not an integer; S01's are integers).
  expect_near_all(got->exo.offset, truth->exo.offset, 0.5, "exo.offset");
  expect_near_all(got->glove.flat_raw, truth->glove.flat_raw, 0.5, "glove.flat_raw");
  expect_near_all(got->glove.fist_raw, truth->glove.fist_raw, 0.5, "glove.fist_raw");
  expect_near_all(got->glove.offset, truth->glove.offset, 0.5, "glove.offset");
  expect_near_all(got->glove.gain_rad, truth->glove.gain_rad, 0.0, "glove.gain_rad (the template's)");
  EXPECT_EQ(got->arm.upper_arm_m, truth->arm.upper_arm_m);
}

TEST(CalibrateE2e, AFistNeverHeldIsRefusedNamingThePoseAndTheGlove) {
  const std::string dir = work_dir("no-fist");
  const std::string out = dir + "/S01.toml";
  Emulator e = start_emulator(fixture("S01.toml"));
  ASSERT_FALSE(e.glove.empty()) << e.child.out_text << e.child.err_text;
  int rc = -1;
  const Child c = run_calibrate(e, out, fixture("S01.toml"), [&](const std::string& line) {
    if (line.rfind("calibrate: flat hand: hold", 0) == 0) e.child.send("flat\n");  // and stays flat
  }, &rc);
  stop(e);
  EXPECT_EQ(rc, 1) << c.err_text;
  EXPECT_NE(c.err_text.find("fist: the glove on " + e.glove + " read like the flat hand"), std::string::npos)
      << c.err_text;
  EXPECT_FALSE(std::filesystem::exists(out)) << "nothing written";
}

TEST(CalibrateE2e, APoseThatMovesIsRefusedNamingThePoseAndTheDevice) {
  const std::string dir = work_dir("moving");
  const std::string out = dir + "/S01.toml";
  Emulator e = start_emulator(fixture("S01.toml"));
  ASSERT_FALSE(e.glove.empty()) << e.child.out_text << e.child.err_text;
  e.child.send("reach\n");  // the subject goes on reaching instead of holding the null pose
  int rc = -1;
  const Child c = run_calibrate(e, out, fixture("S01.toml"), [](const std::string&) {}, &rc);
  stop(e);
  EXPECT_EQ(rc, 1) << c.err_text;
  const bool glove = c.err_text.find("null pose: the glove on " + e.glove + " moved") != std::string::npos;
  const bool exo = c.err_text.find("null pose: the exoskeleton on " + e.exo + " moved") != std::string::npos;
  EXPECT_TRUE(glove || exo) << c.err_text;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
