// The daemon-session end-to-end harness: child processes (graspd, `graspctl emulate subject`) with bounded
// stops, and a glove "cable": a pty of our own forwarding both ways to the emulator's glove pty, which a test
// unplugs (the daemon's port hangs up) and plugs back (a new pty behind the same symlink).
#pragma once

#include <sys/types.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "drivers/transport/pty.hpp"
#include "drivers/transport/serial.hpp"

namespace graspd::e2e {

// A child process; stdout and stderr go to `log`. The destructor sends SIGTERM and waits up to 5 s, then SIGKILL.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::filesystem::path& log);
  ~Child();
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  pid_t pid() const { return pid_; }
  // SIGTERM and wait (bounded); returns the exit status as waitpid gives it, or -1 when it had to be killed.
  int stop();

 private:
  pid_t pid_ = -1;
};

// The log's text now.
std::string read_file(const std::filesystem::path& path);
// Polls the log until a line starts with `prefix` (then returns the rest of that line), or "" after timeout_s.
std::string wait_for_line(const std::filesystem::path& log, const std::string& prefix, double timeout_s);

// Forwards between the emulator's glove pty (opened as a serial port) and a pty of our own whose slave is
// reachable at `link` (a symlink the daemon's configuration names).
class GloveCable {
 public:
  GloveCable(const std::string& emulator_pty, std::filesystem::path link);
  ~GloveCable();
  void unplug();  // stops forwarding and closes our pty: the daemon's port hangs up
  void plug();    // a new pty, the symlink re-pointed, forwarding again

 private:
  void forward();
  std::unique_ptr<drivers::transport::SerialPort> emulator_;
  std::unique_ptr<drivers::transport::PtyPair> pty_;
  std::filesystem::path link_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace graspd::e2e
