// The daemon-session end-to-end harness: child processes (graspd, `graspctl emulate subject`) with bounded
// stops, a glove "cable": a pty of our own forwarding both ways to the emulator's glove pty, which a test
// unplugs (the daemon's port hangs up) and plugs back (a new pty behind the same symlink), and a look into the
// take being recorded (its .clip.partial) so a test waits on what the daemon wrote rather than on a sleep.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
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

// SCHED_FIFO at `priority` for the calling thread; false (unchanged) when not permitted. The rig's device side
// (the emulator, the cable) plays hardware, which does not stall: on a loaded host a normal thread can wait
// 100-150 ms for a CPU, longer than the glove's silence bound (100 ms), and the daemon then rightly reports the
// glove lost in a trial meant to be uninterrupted.
bool make_thread_realtime(int priority);
constexpr int kRigPriority = 20;  // as tests/e2e/sim's reader; far below the kernel's own real-time threads

// What the running take's file (<session_dir>/*.clip.partial, the one take in progress) holds so far.
struct TakeSoFar {
  bool found = false;
  std::size_t frames = 0;
  std::size_t glove_raw = 0, exo_raw = 0;  // chunks from each device (start-up copies not counted)
  std::size_t lost = 0, back = 0, gaps = 0;  // TRIAL_EVENT_DEVICE_LOST / _BACK / _GAP
};
TakeSoFar take_so_far(const std::filesystem::path& session_dir);
// Polls take_so_far (every 20 ms) until `done` holds, or timeout_s pass; returns the last look either way.
template <class Done>
TakeSoFar wait_for_take(const std::filesystem::path& session_dir, Done done, double timeout_s);

// Forwards between the emulator's glove pty (opened as a serial port) and a pty of our own whose slave is
// reachable at `link` (a symlink the daemon's configuration names).
class GloveCable {
 public:
  GloveCable(const std::string& emulator_pty, std::filesystem::path link);
  ~GloveCable();
  void unplug();  // stops forwarding, removes the link and closes our pty: the daemon's port hangs up
  void plug();    // a new pty, the symlink re-pointed, forwarding again
  // The longest the emulator side stayed silent while forwarding since the last call (ns): when a trial meant
  // to be whole comes out incomplete, this says whether the rig itself went quiet.
  std::int64_t take_longest_quiet_ns();

 private:
  void forward();
  std::unique_ptr<drivers::transport::SerialPort> emulator_;
  std::unique_ptr<drivers::transport::PtyPair> pty_;
  std::filesystem::path link_;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> longest_quiet_ns_{0};
  std::thread thread_;
};

template <class Done>
TakeSoFar wait_for_take(const std::filesystem::path& session_dir, Done done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  TakeSoFar t = take_so_far(session_dir);
  while (!done(t) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    t = take_so_far(session_dir);
  }
  return t;
}

}  // namespace graspd::e2e
