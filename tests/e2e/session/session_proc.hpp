// A child process for the session end-to-end tests: graspctl with its stdin and stdout on pipes, lines read with
// deadlines, stopped by signal. Every wait is bounded.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <string>
#include <vector>

#include "core/time.hpp"

namespace graspd::e2e {

class Proc {
 public:
  // merge_stderr: the child's stderr goes to the same pipe as its stdout (read as lines alike).
  explicit Proc(const std::vector<std::string>& argv, bool merge_stderr = false) {
    int in[2], out[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      if (merge_stderr) ::dup2(out[1], 2);
      ::close(in[1]);
      ::close(out[0]);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    in_ = in[1];
    out_ = out[0];
  }
  ~Proc() {
    if (in_ >= 0) ::close(in_);
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) ::close(out_);
  }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;

  pid_t pid() const { return pid_; }
  void send(const std::string& line) {
    const std::string l = line + "\n";
    if (in_ >= 0) (void)!::write(in_, l.data(), l.size());
  }
  void close_stdin() {
    if (in_ >= 0) ::close(in_);
    in_ = -1;
  }

  // Reads lines until one satisfies pred (returned) or the deadline passes ("" then). Every line read is kept.
  std::string wait_line(const std::function<bool(const std::string&)>& pred, core::Nanos timeout_ns) {
    const core::Nanos end = core::monotonic_now_ns() + timeout_ns;
    for (;;) {
      while (scanned_ < lines_.size()) {
        if (pred(lines_[scanned_])) return lines_[scanned_++];
        ++scanned_;
      }
      const core::Nanos left = end - core::monotonic_now_ns();
      if (left <= 0 || !read_some(left)) return "";
    }
  }
  std::string wait_for(const std::string& needle, core::Nanos timeout_ns) {
    return wait_line([&](const std::string& l) { return l.find(needle) != std::string::npos; }, timeout_ns);
  }
  // Keeps reading output for this long (so the child never blocks on a full pipe).
  void drain_for(core::Nanos ns) { (void)wait_line([](const std::string&) { return false; }, ns); }

  void signal(int sig) const { ::kill(pid_, sig); }
  // Waits for the exit; returns the exit code, 128 + signal, or -1 on timeout.
  int wait_exit(core::Nanos timeout_ns) {
    const core::Nanos end = core::monotonic_now_ns() + timeout_ns;
    while (core::monotonic_now_ns() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      (void)read_some(20 * core::kNsPerMs);
    }
    return -1;
  }
  const std::vector<std::string>& lines() const { return lines_; }
  std::string output() const {
    std::string s;
    for (const auto& l : lines_) s += l + "\n";
    return s;
  }

 private:
  bool read_some(core::Nanos timeout_ns) {
    pollfd p{out_, POLLIN, 0};
    const int ms = static_cast<int>(std::max<core::Nanos>(1, timeout_ns / core::kNsPerMs));
    if (::poll(&p, 1, std::min(ms, 100)) <= 0) return true;
    char buf[4096];
    const ssize_t n = ::read(out_, buf, sizeof buf);
    if (n <= 0) {
      if (timeout_ns > 0) ::usleep(static_cast<useconds_t>(std::min<core::Nanos>(timeout_ns / 1000, 20000)));
      return n < 0;  // EOF: nothing more will come, but the deadline still bounds the caller
    }
    partial_.append(buf, static_cast<std::size_t>(n));
    for (auto nl = partial_.find('\n'); nl != std::string::npos; nl = partial_.find('\n')) {
      lines_.push_back(partial_.substr(0, nl));
      partial_.erase(0, nl + 1);
    }
    return true;
  }

  pid_t pid_ = -1;
  int in_ = -1, out_ = -1;
  bool exited_ = false;
  std::vector<std::string> lines_;
  std::size_t scanned_ = 0;
  std::string partial_;
};

}  // namespace graspd::e2e
