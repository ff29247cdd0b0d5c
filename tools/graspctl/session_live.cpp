// `graspctl session start|resume` in-process: the glove and the exoskeleton through daemon::DeviceManager, a
// fusion::Fuser, and a recorder::SessionRecorder commanded from the operator's prompt (session_prompt.hpp).
#include <csignal>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/subject.hpp"
#include "daemon/device_manager.hpp"
#include "daemon/session_host.hpp"
#include "fusion/fuser.hpp"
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

std::vector<v1::ClipDeviceInfo> device_infos(const Devices& d) {
  std::vector<v1::ClipDeviceInfo> out(2);
  out[0].set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  out[0].set_name("cyberglove");
  out[0].set_port(d.glove);
  out[0].set_transport(d.glove.rfind("/dev/pts/", 0) == 0 ? "pty" : "serial");
  out[1].set_device(v1::CLIP_DEVICE_GYPSY);
  out[1].set_name("gypsy");
  out[1].set_port(d.exo);
  out[1].set_transport(d.exo.rfind("/dev/pts/", 0) == 0 ? "pty" : "serial");
  return out;
}

// Devices → fusion → recorder, and the operator's commands → recorder, until quit / abort / end of input.
class LiveSession {
 public:
  LiveSession(const Devices& devices, const core::Subject& subject, std::uint32_t attempts)
      : devices_(devices), prompt_(stdin_is_tty(), attempts) {
    if (prompt_.tty()) spdlog::set_level(spdlog::level::warn);  // device log lines would tear the prompt
    recorder::SessionRecorderOptions o;
    o.devices = device_infos(devices);
    recorder_ = std::make_unique<recorder::SessionRecorder>(
        recorder::PosixFileSystem::instance(), [this](const v1::SessionEvent& e) { on_event(e); }, o);
    fusion::FuserOptions fo;
    fo.max_delay_ns = 40 * core::kNsPerMs;  // frames wait for the arm: interpolated, not extrapolated
    auto fuser = fusion::Fuser::create(subject, fo);
    if (!fuser) throw std::runtime_error("subject " + subject.id + ": " + fuser.error().message);
    fuser_.emplace(std::move(*fuser));
  }

  recorder::SessionRecorder& recorder() { return *recorder_; }
  Prompt& prompt() { return prompt_; }
  int run();

 private:
  static bool stdin_is_tty() { return ::isatty(STDIN_FILENO) == 1 && stdout_is_terminal(); }
  void on_event(const v1::SessionEvent& e) {
    if (e.kind() == v1::SessionEvent::TRIAL_STARTED) trial_started_ns_ = e.t_ns();
    prompt_.event(e);
  }
  void start_devices();
  void wait_devices();
  void feed(const std::function<void(fusion::Fuser&)>& add);
  bool dispatch(const Command& c);  // false: leave the loop
  void report(const core::Status& st) {
    if (!st) prompt_.error("session: " + st.error().message);
  }
  // `next` with no take running skips the current trial (stop already moved on to it): say which, so a
  // `start, stop, next` that meant "go on" shows what it did.
  void skip_trial(Nanos now) {
    recorder::SessionRecorder& r = *recorder_;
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
  std::unique_ptr<recorder::SessionRecorder> recorder_;
  std::mutex fuse_mutex_;
  std::optional<fusion::Fuser> fuser_;
  std::vector<fusion::FusedFrame> ready_;
  std::unique_ptr<daemon::DeviceManager> manager_;
  std::atomic<Nanos> trial_started_ns_{0};
};

void LiveSession::feed(const std::function<void(fusion::Fuser&)>& add) {
  std::lock_guard lock(fuse_mutex_);  // held while feeding the recorder so frames reach it in order
  add(*fuser_);
  ready_.clear();
  const Nanos now = core::monotonic_now_ns();
  fuser_->poll(now, ready_);
  for (const auto& f : ready_) recorder_->on_frame(f, now);
}

void LiveSession::start_devices() {
  daemon::DeviceCallbacks cb;
  cb.on_glove = [this](const core::GloveSample& s) { feed([&](fusion::Fuser& f) { f.add_glove(s); }); };
  cb.on_exo = [this](const core::ExoSample& s) { feed([&](fusion::Fuser& f) { f.add_exo(s); }); };
  cb.on_status = [this](const v1::DeviceStatus& s) {
    recorder_->on_device_status(s, core::monotonic_now_ns());
    prompt_.device(s);
  };
  // Raw chunks and state changes both go to the recorder, which keeps each device's start-up exchange for every
  // take (it exists before the devices start; per device, both arrive on that device's thread in order).
  cb.on_raw = [this](const daemon::RawChunk& c) { recorder_->on_raw(daemon::raw_chunk_record(c), core::monotonic_now_ns()); };
  std::vector<daemon::DeviceConfig> configs(2);
  configs[0].name = "glove";
  configs[0].kind = "cyberglove";
  configs[0].path = devices_.glove;
  configs[1].name = "exo";
  configs[1].kind = "gypsy";
  configs[1].path = devices_.exo;
  manager_ = std::make_unique<daemon::DeviceManager>(configs, cb);
  if (auto st = manager_->start(); !st) throw std::runtime_error("devices: " + st.error().message);
}

void LiveSession::wait_devices() {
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

bool LiveSession::dispatch(const Command& c) {
  const Nanos now = core::monotonic_now_ns();
  recorder::SessionRecorder& r = *recorder_;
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

int LiveSession::run() {
  start_devices();
  wait_devices();
  Nanos next_draw = 0;
  bool eof = false;
  while (!g_stop) {
    const Command c = prompt_.read(50 * core::kNsPerMs, eof);
    if (!dispatch(c)) break;
    const Nanos now = core::monotonic_now_ns();
    recorder_->tick(now);
    if (now >= next_draw) {
      prompt_.refresh(recorder_->status(), now, trial_started_ns_.load());
      next_draw = now + 250 * core::kNsPerMs;
    }
    if (eof) break;
  }
  const bool aborted = recorder_->manifest().state == "aborted";
  if (!aborted) (void)recorder_->suspend(core::monotonic_now_ns());
  manager_->stop();
  const auto m = recorder_->manifest();
  if (m.state == "suspended") {
    prompt_.message("session: quit; resume with `graspctl session resume " + recorder_->session_dir() + "`");
  }
  return 0;
}

// SUBJECT-OBJECT-<UTC date and time>, as graspd names a session it starts without an id.
std::string default_session_id(const std::string& subject, const std::string& object) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
  return subject + "-" + object + "-" + stamp;
}

recorder::SessionPlan make_plan(const StartArgs& a, const core::Subject& subject, const std::string& toml) {
  recorder::SessionPlan plan;
  plan.session_id = a.session_id.empty() ? default_session_id(subject.id, a.object) : a.session_id;
  plan.subject = subject;
  plan.subject_toml = toml;
  plan.object = {a.object, {a.center[0], a.center[1], a.center[2]}, {a.size[0], a.size[1], a.size[2]},
                 a.object_margin_m};
  if (!a.angles.empty()) plan.angles_deg = a.angles;
  plan.attempts = a.attempts;
  plan.shuffle = a.shuffle;
  plan.seed = a.seed;
  plan.auto_trigger = a.auto_trigger;
  plan.trigger.onset_speed_mps = a.onset_speed;
  plan.trigger.offset_speed_mps = a.offset_speed;
  return plan;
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
    LiveSession live(a.devices, *subject, a.attempts);
    if (auto st = live.recorder().start(make_plan(a, *subject, toml), a.out, core::monotonic_now_ns()); !st) {
      return fail_with(st.error().message, 1);
    }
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
    LiveSession live(a.devices, *subject, m->plan->attempts);
    if (auto st = live.recorder().resume(a.dir, core::monotonic_now_ns()); !st) {
      return fail_with(st.error().message, 1);
    }
    return live.run();
  } catch (const std::exception& e) {
    return fail_with(std::string("session resume: ") + e.what(), 1);
  }
}

}  // namespace graspd::tools::session_cli
