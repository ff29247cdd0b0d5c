// The operator's prompt of `graspctl session`: terminal block and keys, or JSON lines and line commands.
#include "tools/graspctl/session_prompt.hpp"

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

namespace graspd::tools::session_cli {
namespace {

std::string json_of(const google::protobuf::Message& m) {
  std::string out;
  google::protobuf::util::JsonPrintOptions o;
  o.preserve_proto_field_names = true;
  o.always_print_primitive_fields = true;
  (void)google::protobuf::util::MessageToJsonString(m, &out, o);
  return out;
}

const char* state_word(v1::DeviceState s) {
  switch (s) {
    case v1::DEVICE_STATE_CONNECTED: return "connected";
    case v1::DEVICE_STATE_LOST: return "LOST";
    case v1::DEVICE_STATE_RECONNECTING: return "reconnecting";
    case v1::DEVICE_STATE_OFFLINE: return "offline";
    default: return "unknown";
  }
}

std::string event_text(const v1::SessionEvent& e) {
  std::string kind = v1::SessionEvent::Kind_Name(e.kind());
  std::transform(kind.begin(), kind.end(), kind.begin(), [](unsigned char c) { return std::tolower(c); });
  std::replace(kind.begin(), kind.end(), '_', ' ');
  std::string s = kind;
  if (!e.trial_id().empty()) s += " " + e.trial_id();
  if (!e.clip().empty()) s += " → " + e.clip();
  if (!e.message().empty()) s += ": " + e.message();
  return s + fmt::format("  [{}/{}]", e.clips_done(), e.clips_total());
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace

Command parse_command_line(const std::string& raw) {
  const std::string line = trim(raw);
  if (line.empty()) return {};
  const auto sp = line.find(' ');
  const std::string word = line.substr(0, sp);
  const std::string rest = sp == std::string::npos ? "" : trim(line.substr(sp + 1));
  if (word == "start") return {Command::start, ""};
  if (word == "stop") return {Command::stop, ""};
  if (word == "next" || word == "n") return {Command::next, ""};
  if (word == "redo" || word == "r") return {Command::redo, ""};
  if (word == "note" || word == "t") return {Command::note, rest};
  if (word == "abort" || word == "a") return {Command::abort, ""};
  if (word == "quit" || word == "q") return {Command::quit, ""};
  if (word == "wait") return {Command::wait, rest};
  if (word == "status") return {Command::status, ""};
  return {Command::unknown, line};
}

Command parse_key(char key) {
  switch (key) {
    case ' ': case '\n': case '\r': return {Command::toggle, ""};
    case 'n': return {Command::next, ""};
    case 'r': return {Command::redo, ""};
    case 't': return {Command::note, ""};
    case 'a': return {Command::abort, ""};
    case 'q': return {Command::quit, ""};
    default: return {};
  }
}

Prompt::Prompt(bool tty, std::uint32_t attempts) : tty_(tty), attempts_(attempts) {
  if (!tty_) return;
  termios t{};
  if (::tcgetattr(STDIN_FILENO, &t) != 0) return;
  saved_ = t;
  t.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  ::tcsetattr(STDIN_FILENO, TCSANOW, &t);
}

Prompt::~Prompt() {
  if (saved_) ::tcsetattr(STDIN_FILENO, TCSANOW, &*saved_);
  if (tty_) std::cout << std::endl;
}

void Prompt::clear_block() {
  if (block_lines_ > 0) std::cout << fmt::format("\r\033[{}F\033[J", block_lines_);
  else std::cout << "\r\033[J";
  block_lines_ = 0;
}

void Prompt::draw_block() {
  std::cout << block_ << std::flush;
  block_lines_ = static_cast<int>(std::count(block_.begin(), block_.end(), '\n'));
}

void Prompt::event(const v1::SessionEvent& e) {
  std::lock_guard lock(mutex_);
  if (!tty_) {
    std::cout << "{\"session_event\":" << json_of(e) << "}" << std::endl;
    return;
  }
  clear_block();
  std::cout << event_text(e) << "\n";
  draw_block();
}

void Prompt::device(const v1::DeviceStatus& d) {
  std::lock_guard lock(mutex_);
  auto it = devices_.find(d.device());
  const bool changed = it == devices_.end() || it->second.state() != d.state();
  devices_[d.device()] = d;
  if (!changed) return;
  if (!tty_) {
    std::cout << "{\"device_status\":" << json_of(d) << "}" << std::endl;
    return;
  }
  clear_block();
  std::cout << fmt::format("device {} ({}): {} — {}\n", d.device(), d.kind(), state_word(d.state()), d.message());
  draw_block();
}

bool Prompt::all_devices_connected() const {
  auto& self = const_cast<Prompt&>(*this);
  std::lock_guard lock(self.mutex_);
  if (devices_.size() < 2) return false;
  return std::all_of(devices_.begin(), devices_.end(),
                     [](const auto& kv) { return kv.second.state() == v1::DEVICE_STATE_CONNECTED; });
}

void Prompt::message(const std::string& text) {
  std::lock_guard lock(mutex_);
  if (!tty_) {
    std::cerr << text << std::endl;
    return;
  }
  clear_block();
  std::cout << text << "\n";
  draw_block();
}

void Prompt::error(const std::string& text) {
  std::lock_guard lock(mutex_);
  if (!tty_) {
    std::cout << nlohmann::json{{"error", text}}.dump() << std::endl;
    std::cerr << "graspctl " << text << std::endl;
    return;
  }
  clear_block();
  std::cout << "! " << text << "\n";
  draw_block();
}

void Prompt::status_line(const v1::SessionStatus& s) {
  std::lock_guard lock(mutex_);
  if (!tty_) std::cout << "{\"session_status\":" << json_of(s) << "}" << std::endl;
}

void Prompt::refresh(const v1::SessionStatus& s, core::Nanos now_ns, core::Nanos trial_started_ns) {
  if (!tty_) return;
  std::lock_guard lock(mutex_);
  std::string b;
  if (s.trial_id().empty()) {
    b += s.active() ? "no trial pending\n" : "session " + std::string(s.clips_done() == s.clips_total() ?
                                                                     "finished" : "not active") + "\n";
  } else {
    const std::string state = s.trial_running()
        ? fmt::format("\033[1;31m● RECORDING {:.1f} s\033[0m", static_cast<double>(now_ns - trial_started_ns) / 1e9)
        : (s.auto_trigger() ? "armed: starts on motion onset" : "ready: space to start");
    b += fmt::format("\033[1m{}\033[0m  angle {}°  attempt {}/{}   {}\n", s.trial_id(), s.angle_deg(), s.attempt(),
                     attempts_, state);
  }
  const std::uint32_t total = std::max<std::uint32_t>(s.clips_total(), 1);
  const int filled = static_cast<int>(std::lround(40.0 * s.clips_done() / total));
  b += fmt::format("[{}{}] {}/{} complete", std::string(static_cast<std::size_t>(filled), '#'),
                   std::string(static_cast<std::size_t>(40 - filled), '.'), s.clips_done(), s.clips_total());
  if (!s.last_trial_id().empty()) b += fmt::format("   last {} {}", s.last_trial_id(), s.last_trial_status());
  b += "\n";
  for (const auto& [name, d] : devices_) {
    b += fmt::format("  {:<6} {:<12} {:7.1f} Hz  {} errors  {} reconnects\n", name, state_word(d.state()),
                     d.health().rate_hz(), d.health().errors(), d.health().reconnects());
  }
  b += "space start/stop (stop moves on)  n skip this trial  r redo  t note  a abort  q quit\n";
  if (b == block_) return;
  clear_block();
  block_ = b;
  draw_block();
}

std::string Prompt::read_note_line() {
  if (saved_) ::tcsetattr(STDIN_FILENO, TCSANOW, &*saved_);
  {
    std::lock_guard lock(mutex_);
    clear_block();
    std::cout << "note: " << std::flush;
  }
  std::string line;
  std::getline(std::cin, line);
  if (saved_) {
    termios t = *saved_;
    t.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    ::tcsetattr(STDIN_FILENO, TCSANOW, &t);
  }
  std::lock_guard lock(mutex_);
  block_.clear();
  return trim(line);
}

Command Prompt::read(core::Nanos timeout_ns, bool& eof) {
  eof = false;
  auto take_line = [&]() -> std::optional<Command> {
    const auto nl = pending_input_.find('\n');
    if (nl == std::string::npos) return std::nullopt;
    const std::string line = pending_input_.substr(0, nl);
    pending_input_.erase(0, nl + 1);
    return parse_command_line(line);
  };
  if (!tty_) {
    if (auto c = take_line()) return *c;
  }
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(timeout_ns / core::kNsPerMs)) <= 0) return {};
  char buf[512];
  const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
  if (n <= 0) {
    eof = n == 0;  // a read error (EINTR) is not the end of input
    if (eof && !tty_ && !pending_input_.empty()) {
      pending_input_ += '\n';
      if (auto c = take_line()) return *c;
    }
    return {};
  }
  if (tty_) {
    Command c = parse_key(buf[0]);
    if (c.kind == Command::note) c.text = read_note_line();
    return c;
  }
  pending_input_.append(buf, static_cast<std::size_t>(n));
  if (auto c = take_line()) return *c;
  return {};
}

}  // namespace graspd::tools::session_cli
