// For tests that start a program (graspctl) with its standard output, and when asked its standard error, on
// pipes: bounded reads of what it writes, and bounded waits and stops. A child still running when the test is done
// with it is killed and reaped, so a failed assertion leaves no process behind.
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/time.hpp"

namespace graspd::testing {

// Reads from fd until `lines` newlines have arrived (0: until the writer closes it), the fd is at its end, or
// timeout_ns has passed; returns all it read (which may run past the last line asked for).
inline std::string read_lines(int fd, int lines, core::Nanos timeout_ns) {
  std::string text;
  const core::Nanos end = core::monotonic_now_ns() + timeout_ns;
  const auto enough = [&] { return lines > 0 && std::count(text.begin(), text.end(), '\n') >= lines; };
  while (!enough() && core::monotonic_now_ns() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[512];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

class Child {
 public:
  // Starts `path` with `argv` (argv[0] first); its stdout on a pipe, its stderr too when capture_stderr (else it
  // is the test's). started() is false when the pipes or the fork failed.
  Child(const std::string& path, const std::vector<std::string>& argv, bool capture_stderr = false) {
    int out[2] = {-1, -1}, err[2] = {-1, -1};
    if (::pipe(out) != 0) return;
    if (capture_stderr && ::pipe(err) != 0) {
      ::close(out[0]), ::close(out[1]);
      return;
    }
    std::vector<char*> args;  // built before the fork: the child only dup2s and execs
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      if (capture_stderr) ::dup2(err[1], 2);
      for (int fd : {out[0], out[1], err[0], err[1]}) {
        if (fd >= 0) ::close(fd);
      }
      ::execv(path.c_str(), args.data());
      ::_exit(127);
    }
    ::close(out[1]);
    if (capture_stderr) ::close(err[1]);
    out_ = out[0];
    err_ = err[0];
    if (pid_ < 0) close_pipes();
  }
  ~Child() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
    }
    close_pipes();
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // Bounded reads of the child's stdout / stderr (read_lines above).
  std::string read_out(int lines, core::Nanos timeout_ns) { return read_lines(out_, lines, timeout_ns); }
  std::string read_err(int lines, core::Nanos timeout_ns) { return read_lines(err_, lines, timeout_ns); }
  // The test reads no more of its stdout (a child that writes more then gets SIGPIPE, as a closed pipe gives).
  void close_out() {
    if (out_ >= 0) ::close(out_);
    out_ = -1;
  }
  // Waits up to within_ns for the child to end; true when it has (status() is then its wait status).
  bool wait(core::Nanos within_ns) {
    if (!started()) return false;
    const core::Nanos end = core::monotonic_now_ns() + within_ns;
    while (running() && core::monotonic_now_ns() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return !running();
  }
  // Sends `sig` and waits up to within_ns; a child still running then is killed (SIGKILL) and reaped. True when it
  // ended within the bound.
  bool stop(int sig, core::Nanos within_ns) {
    if (!started()) return false;
    if (running()) ::kill(pid_, sig);
    const bool ended = wait(within_ns);
    if (!ended) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      reaped_ = true;
    }
    return ended;
  }
  int status() const { return status_; }  // the wait status; -1 until the child was reaped
  bool exited_with(int code) const { return reaped_ && WIFEXITED(status_) && WEXITSTATUS(status_) == code; }

 private:
  bool running() {
    if (!started() || reaped_) return false;
    int st = -1;
    const pid_t r = ::waitpid(pid_, &st, WNOHANG);
    if (r == pid_) status_ = st;
    reaped_ = r != 0;  // ended (or not ours to wait for any more)
    return !reaped_;
  }
  void close_pipes() {
    close_out();
    if (err_ >= 0) ::close(err_);
    err_ = -1;
  }

  pid_t pid_ = -1;
  int out_ = -1, err_ = -1;
  int status_ = -1;
  bool reaped_ = false;
};

}  // namespace graspd::testing
