// `graspctl session start|resume` in-process: the capture library's pipeline (capture::Capture: the device
// manager, fusion by the one policy, the recording host) with the operator's prompt (session_prompt.hpp) as its
// event sink and the recorder commanded from that prompt.
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "capture/capture.hpp"
#include "capture/session_plan.hpp"
#include "core/subject.hpp"
#include "recorder/session.hpp"
#include "recorder/session_manifest.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/session_cli.hpp"
#include "tools/graspctl/session_prompt.hpp"

namespace graspd::tools::session_cli {
namespace {

namespace v1 = graspd::v1;
using core::Nanos;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

void install_signals() {
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  ::sigaction(SIGHUP, &sa, nullptr);
}

// The glove and the exoskeleton of --glove / --exo, as graspd.toml's [[device]] entries would name them.
std::vector<capture::DeviceConfig> device_configs(const Devices& d) {
  std::vector<capture::DeviceConfig> configs(2);
  configs[0].name = "glove";
  configs[0].kind = "cyberglove";
  configs[0].path = d.glove;
  configs[1].name = "exo";
  configs[1].kind = "gypsy";
  configs[1].path = d.exo;
  return configs;
}

// The operator's prompt on the capture pipeline: its events shown, its commands to the recorder, until quit /
// abort / end of input.
class PromptSession final : public capture::EventSink {
 public:
  PromptSession(const Devices& devices, const core::Subject& subject, std::uint32_t attempts)
      : devices_(devices), prompt_(stdin_is_tty(), attempts) {
    if (prompt_.tty()) spdlog::set_level(spdlog::level::warn);  // device log lines would tear the prompt
    capture::CaptureOptions o;
    o.subject = subject;
    o.devices = device_configs(devices);
    o.stop_reason = "graspctl stopped";
    o.front_end_name = "prompt";
    o.front_end = {true, 1024};  // the prompt writes to a terminal: never on a device's thread
    auto c = capture::Capture::start(std::move(o), *this);
    if (!c) throw std::runtime_error(c.error().message);
    capture_ = std::move(*c);
  }
  ~PromptSession() override { capture_.reset(); }

  capture::RecordingHost& host() { return *capture_->recording(); }
  recorder::SessionRecorder& recorder() { return host().recorder(); }
  int run();

  // EventSink: what the pipeline publishes, for the prompt (frames and predictions are not shown).
  void publish(const v1::Prediction&) override {}
  void publish(const v1::FusedFrame&) override {}
  void publish(const v1::DeviceStatus& s) override { prompt_.device(s); }
  void publish(const v1::SessionEvent& e) override {
    if (e.kind() == v1::SessionEvent::TRIAL_STARTED) trial_started_ns_ = e.t_ns();
    prompt_.event(e);
  }

 private:
  static bool stdin_is_tty() { return ::isatty(STDIN_FILENO) == 1 && stdout_is_terminal(); }
  void wait_devices();
  bool dispatch(const Command& c);  // false: leave the loop
  void report(const core::Status& st) {
    if (!st) prompt_.error("session: " + st.error().message);
  }
  // `next` with no take running skips the current trial (stop already moved on to it): say which, so a
  // `start, stop, next` that meant "go on" shows what it did.
  void skip_trial(Nanos now) {
    recorder::SessionRecorder& r = recorder();
    const bool running = r.trial_running();
    const std::string was = r.status().trial_id();
    const core::Status st = r.next(now);
    report(st);
    if (!st || running || was.empty()) return;
    const std::string now_on = r.status().trial_id();
    prompt_.message("session: next skipped " + was + " (still pending: it comes round again at the end)" +
                    (now_on.empty() ? std::string() : "; now on " + now_on));
  }

  Devices devices_;
  Prompt prompt_;
  std::atomic<Nanos> trial_started_ns_{0};
  std::unique_ptr<capture::Capture> capture_;  // last: its threads call the prompt until it is gone
};

void PromptSession::wait_devices() {
  const Nanos end = core::monotonic_now_ns() + static_cast<Nanos>(devices_.wait_devices_s * 1e9);
  while (!g_stop && !prompt_.all_devices_connected() && core::monotonic_now_ns() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!prompt_.all_devices_connected()) {
    prompt_.message(fmt::format("session: devices not all streaming after {:.0f} s (glove {}, exo {}); "
                                "trials started now are recorded incomplete", devices_.wait_devices_s,
                                devices_.glove, devices_.exo));
  }
}

bool PromptSession::dispatch(const Command& c) {
  const Nanos now = core::monotonic_now_ns();
  recorder::SessionRecorder& r = recorder();
  switch (c.kind) {
    case Command::none: return true;
    case Command::toggle: report(r.trial_running() ? r.stop_trial(now) : r.start_trial(now)); return true;
    case Command::start: report(r.start_trial(now)); return true;
    case Command::stop: report(r.stop_trial(now)); return true;
    case Command::next: skip_trial(now); return true;
    case Command::redo: report(r.redo(now)); return true;
    case Command::note:
      if (c.text.empty()) prompt_.error("session note: no text");
      else report(r.note(c.text, now));
      return true;
    case Command::abort: report(r.abort(now)); return false;
    case Command::quit: return false;
    case Command::status: prompt_.status_line(r.status()); return true;
    case Command::wait: {
      const Nanos end = now + static_cast<Nanos>(std::atof(c.text.c_str()) * 1e9);
      while (!g_stop && core::monotonic_now_ns() < end) {
        r.tick(core::monotonic_now_ns());
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      return true;
    }
    case Command::unknown:
      prompt_.error("session: unknown command \"" + c.text +
                    "\" (start, stop, next, redo, note TEXT, abort, quit, wait SECONDS, status)");
      return true;
  }
  return true;
}

int PromptSession::run() {
  wait_devices();
  Nanos next_draw = 0;
  bool eof = false;
  while (!g_stop) {
    const Command c = prompt_.read(50 * core::kNsPerMs, eof);
    if (!dispatch(c)) break;
    const Nanos now = core::monotonic_now_ns();
    recorder().tick(now);
    if (now >= next_draw) {
      prompt_.refresh(recorder().status(), now, trial_started_ns_.load());
      next_draw = now + 250 * core::kNsPerMs;
    }
    if (eof) break;
  }
  const bool aborted = recorder().manifest().state == "aborted";
  if (!aborted) (void)recorder().suspend(core::monotonic_now_ns());
  capture_->stop_devices();
  const auto m = recorder().manifest();
  if (m.state == "suspended") {
    prompt_.message("session: quit; resume with `graspctl session resume " + recorder().session_dir() + "`");
  }
  return 0;
}

int fail_with(const std::string& text, int code) {
  std::cerr << "graspctl " << text << "\n";
  return code;
}

}  // namespace

int run_start(const StartArgs& a) {
  if (a.daemon) return run_remote_start(a);
  if (a.devices.glove.empty() || a.devices.exo.empty()) {
    return fail_with("session start: --glove and --exo are required (or --daemon)", 2);
  }
  auto subject = core::load_subject(a.subject);
  if (!subject) return fail_with("session start: " + subject.error().message, 2);
  auto text = recorder::read_whole_file(a.subject);
  const std::string toml = text ? std::string(text->begin(), text->end()) : "";
  try {
    install_signals();
    auto plan = capture::session_plan(start_request(a), *subject, toml);
    if (!plan) return fail_with("session start: " + plan.error().message, 1);
    PromptSession live(a.devices, *subject, a.attempts);
    if (auto st = live.host().start(*plan, a.out); !st) return fail_with(st.error().message, 1);
    return live.run();
  } catch (const std::exception& e) {
    return fail_with(std::string("session start: ") + e.what(), 1);
  }
}

int run_resume(const ResumeArgs& a) {
  if (a.daemon) return run_remote_resume(a);
  if (a.devices.glove.empty() || a.devices.exo.empty()) {
    return fail_with("session resume: --glove and --exo are required (or --daemon)", 2);
  }
  auto m = recorder::load_manifest(a.dir);
  if (!m) return fail_with("session resume: " + m.error().message, 1);
  if (!m->plan) return fail_with("session resume: " + a.dir + ": not a guided session (no \"plan\")", 1);
  auto subject = core::parse_subject(m->plan->subject_toml, a.dir + "/session.json plan.subject_toml");
  if (!subject) return fail_with("session resume: " + subject.error().message, 1);
  try {
    install_signals();
    PromptSession live(a.devices, *subject, m->plan->attempts);
    if (auto st = live.host().resume(a.dir); !st) return fail_with(st.error().message, 1);
    return live.run();
  } catch (const std::exception& e) {
    return fail_with(std::string("session resume: ") + e.what(), 1);
  }
}

}  // namespace graspd::tools::session_cli
