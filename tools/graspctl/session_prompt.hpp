// What `graspctl session start|resume` shows and reads: on a terminal, a prompt block (trial, angle, attempt
// n/N, a progress bar for the whole session, a device-health line per device refreshed ~4 Hz) above which
// events scroll, and single keys; otherwise one JSON line per event and one command per input line.
#pragma once

#include <map>
#include <mutex>
#include <optional>
#include <string>

#include <termios.h>

#include "core/time.hpp"
#include "graspd/v1/graspd.pb.h"

namespace graspd::tools::session_cli {

// One operator command, parsed from a key or a line.
struct Command {
  enum Kind { none, toggle, start, stop, next, redo, note, abort, quit, wait, status, unknown } kind = none;
  std::string text;  // note: the text; wait: seconds; unknown: the input
};

// "start" | "stop" | "next" | "redo" | "note TEXT" | "abort" | "quit" | "wait SECONDS" | "status"; blank = none.
Command parse_command_line(const std::string& line);
// space / enter: toggle, n, r, t (note, text read by the caller), a, q.
Command parse_key(char key);

class Prompt {
 public:
  Prompt(bool tty, std::uint32_t attempts_per_angle);
  ~Prompt();  // restores the terminal
  Prompt(const Prompt&) = delete;
  Prompt& operator=(const Prompt&) = delete;

  bool tty() const { return tty_; }
  void event(const v1::SessionEvent& e);
  // Keeps the device's last status; prints a JSON line (not a terminal) when its state changed.
  void device(const v1::DeviceStatus& d);
  void message(const std::string& text);                 // an operator-facing line (stderr when not a terminal)
  void error(const std::string& text);                   // a command that failed: stderr + a JSON line
  void status_line(const v1::SessionStatus& s);          // the `status` command's answer
  void refresh(const v1::SessionStatus& s, core::Nanos now_ns, core::Nanos trial_started_ns);  // terminal only

  // Waits up to timeout_ns for input; returns the next command (none on timeout). eof set at end of input.
  Command read(core::Nanos timeout_ns, bool& eof);
  bool all_devices_connected() const;

 private:
  void clear_block();  // under mutex_
  void draw_block();   // under mutex_
  std::string read_note_line();

  bool tty_;
  std::uint32_t attempts_;
  std::mutex mutex_;
  std::map<std::string, v1::DeviceStatus> devices_;
  std::string block_;       // the prompt block as last drawn
  int block_lines_ = 0;
  std::string pending_input_;
  std::optional<termios> saved_;
};

}  // namespace graspd::tools::session_cli
