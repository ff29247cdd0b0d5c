// RecordingHost: the session control requests, the recorder's feeds and its events, on the capture pipeline.
#include "capture/recording_host.hpp"

#include <sys/statvfs.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "capture/request_files.hpp"
#include "capture/session_plan.hpp"
#include "capture/thread_name.hpp"
#include "matcher/zones.hpp"
#include "recorder/session_manifest.hpp"

namespace graspd::capture {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;
using core::Nanos;

namespace {

void set_error(v1::Reply& reply, v1::ErrorCode code, const std::string& message) {
  reply.mutable_error()->set_code(code);
  reply.mutable_error()->set_message(message);
}

bool is_session_request(v1::ClientMessage::BodyCase c) {
  switch (c) {
    case v1::ClientMessage::kSessionStart:
    case v1::ClientMessage::kSessionResume:
    case v1::ClientMessage::kSessionNote:
    case v1::ClientMessage::kSessionNext:
    case v1::ClientMessage::kStartTrial:
    case v1::ClientMessage::kStopTrial:
    case v1::ClientMessage::kRedoTrial:
    case v1::ClientMessage::kAbortSession:
    case v1::ClientMessage::kSessionStatus: return true;
    default: return false;
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// "812 KiB free in DIR" (statvfs), or "" when it cannot be asked.
std::string free_space_text(const std::string& dir) {
  struct statvfs v {};
  if (dir.empty() || ::statvfs(dir.c_str(), &v) != 0) return "";
  const double kib = static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize) / 1024.0;
  return kib < 10240 ? fmt::format("{:.0f} KiB free in {}", kib, dir)
                     : fmt::format("{:.0f} MiB free in {}", kib / 1024, dir);
}

std::string waiting_summary(const recorder::SessionManifest& m) {
  std::uint32_t complete = 0;
  std::vector<std::string> recording;
  for (const auto& t : m.trials) {
    complete += t.status == "complete" ? 1 : 0;
    if (t.status == "recording") recording.push_back(t.clip.empty() ? t.trial_id : t.clip);
  }
  const char* how = m.state == "active" ? "left active (graspd did not stop it: a crash?)"
                                        : "suspended when graspd stopped";
  std::string text = fmt::format("{}, {}/{} complete", how, complete, m.trials.size());
  for (const auto& clip : recording) text += ", take " + clip + " interrupted mid-trial";
  return text;
}

}  // namespace

std::vector<WaitingSession> find_waiting_sessions(const std::string& clips_dir) {
  std::vector<std::pair<fs::file_time_type, WaitingSession>> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(clips_dir, ec)) {
    const fs::path manifest = e.path() / std::string(recorder::kManifestFile);
    if (!fs::exists(manifest, ec)) continue;
    auto m = recorder::load_manifest(e.path().string());
    if (!m || (m->state != "active" && m->state != "suspended")) continue;
    WaitingSession w{e.path().filename().string(), e.path().string(), std::move(*m), ""};
    w.summary = waiting_summary(w.manifest);
    found.emplace_back(fs::last_write_time(manifest, ec), std::move(w));
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<WaitingSession> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;  // newest first
}

v1::ClipDeviceInfo clip_device_info(const DeviceConfig& d) {
  v1::ClipDeviceInfo info;
  info.set_device(d.kind == "cyberglove" ? v1::CLIP_DEVICE_CYBERGLOVE
                  : d.kind == "gypsy"    ? v1::CLIP_DEVICE_GYPSY
                                         : v1::CLIP_DEVICE_UNSPECIFIED);
  info.set_name(d.kind);
  info.set_port(d.transport == "can" ? d.can_interface : d.selector());
  info.set_transport(d.transport == "can" ? "can" : "serial");
  (*info.mutable_options())["config_name"] = d.name;
  return info;
}

v1::RawChunk raw_chunk_record(const RawChunk& c) {
  v1::RawChunk r;
  r.set_device(c.kind == "cyberglove" ? v1::CLIP_DEVICE_CYBERGLOVE
               : c.kind == "gypsy"    ? v1::CLIP_DEVICE_GYPSY
                                      : v1::CLIP_DEVICE_UNSPECIFIED);
  r.set_device_name(std::string(c.device));
  r.set_direction(c.direction == drivers::transport::Direction::from_device ? v1::RAW_DIRECTION_FROM_DEVICE
                                                                             : v1::RAW_DIRECTION_TO_DEVICE);
  r.set_host_ns(c.host_ns);
  r.set_data(std::string(reinterpret_cast<const char*>(c.bytes.data()), c.bytes.size()));
  if (c.is_can) r.set_can_id(c.can_id);
  return r;
}

RecordingHost::RecordingHost(EventSink& sink, Pipeline& pipeline, RecordingHostOptions options)
    : sink_(sink), pipeline_(pipeline), options_(std::move(options)) {
  recorder::SessionRecorderOptions ro;
  for (const DeviceConfig& d : options_.devices) ro.devices.push_back(clip_device_info(d));
  ro.fuse_delay_ns = pipeline_.fusion_policy().recorded_delay_ns;
  recorder::FileSystem& files = options_.fs ? *options_.fs : recorder::PosixFileSystem::instance();
  recorder_ = std::make_unique<recorder::SessionRecorder>(
      files, [this](const v1::SessionEvent& e) { on_session_event(e); }, ro);
  waiting_ = find_waiting_sessions(options_.clips_dir);
  for (const WaitingSession& w : waiting_) {
    spdlog::warn("session {} in {} is waiting: {}; resume it with `graspctl session resume --daemon {}`", w.id, w.dir,
                 w.summary, w.id);
  }
  ticker_ = std::thread([this] {
    name_this_thread("rec-tick");
    while (!stopping_.load()) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(options_.tick_ns));
      recorder_->tick(core::monotonic_now_ns());
    }
  });
}

RecordingHost::~RecordingHost() {
  stopping_.store(true);
  if (ticker_.joinable()) ticker_.join();
  if (recorder_->active()) {
    if (auto st = recorder_->suspend(core::monotonic_now_ns(), options_.stop_reason); !st) {
      spdlog::warn("session: suspend: {}", st.error().message);
    }
  }
}

void RecordingHost::on_raw(const RawChunk& chunk) { on_raw_record(raw_chunk_record(chunk)); }

void RecordingHost::on_raw_record(const v1::RawChunk& chunk) { recorder_->on_raw(chunk, core::monotonic_now_ns()); }

void RecordingHost::on_frame(const fusion::FusedFrame& frame) { recorder_->on_frame(frame, core::monotonic_now_ns()); }

void RecordingHost::on_device_status(const v1::DeviceStatus& status) {
  recorder_->on_device_status(status, core::monotonic_now_ns());
}

void RecordingHost::on_session_event(const v1::SessionEvent& e) {
  {
    std::lock_guard lock(log_mutex_);
    const std::string dir = recorder_->session_dir();
    if (e.kind() == v1::SessionEvent::TRIAL_FAILED) {
      if (e.trial_id().empty() || e.message().rfind("session.json", 0) == 0) {
        spdlog::warn("session {}: {} ({})", e.session_id(), e.message(), dir);
      } else {
        ++failed_takes_;
        spdlog::warn("session {}: trial {} failed, {}: {}; the trial stays pending", e.session_id(), e.trial_id(),
                     e.clip().empty() ? "no file written" : "file " + (fs::path(dir) / e.clip()).string(), e.message());
      }
    } else if (e.kind() == v1::SessionEvent::TRIAL_STARTED && failed_takes_ > 0) {
      const std::string space = free_space_text(dir);
      spdlog::info("session {}: recording again after {} failed take{}: trial {} into {}{}", e.session_id(),
                   failed_takes_, failed_takes_ == 1 ? "" : "s", e.trial_id(), e.clip(),
                   space.empty() ? "" : " (" + space + ")");
      failed_takes_ = 0;
    }
  }
  sink_.publish(e);
}

void RecordingHost::fill_waiting(v1::SessionStatus& st) const {
  if (has_session_.load() || waiting_.empty() || !st.session_id().empty()) return;
  const WaitingSession& w = waiting_.front();
  st.set_session_id(w.manifest.session_id);
  st.set_subject(w.manifest.subject_id);
  st.set_object(w.manifest.object_name);
  st.set_object_margin_m(w.manifest.object_margin_m);
  st.set_session_dir(w.dir);
  std::uint32_t complete = 0;
  for (const auto& t : w.manifest.trials) complete += t.status == "complete" ? 1 : 0;
  st.set_clips_done(complete);
  st.set_clips_total(static_cast<std::uint32_t>(w.manifest.trials.size()));
  std::string text = fmt::format("interrupted session waiting in {}: {}; resume it with `graspctl session resume "
                                 "--daemon {}`", w.dir, w.summary, w.id);
  if (waiting_.size() > 1) text += fmt::format(" ({} more waiting in {})", waiting_.size() - 1, options_.clips_dir);
  st.set_last_message(text);
}

void RecordingHost::handle(const v1::ClientMessage& request, v1::Reply& reply) {
  switch (request.body_case()) {
    case v1::ClientMessage::kSessionStart: handle_start(request.session_start(), reply); break;
    case v1::ClientMessage::kSessionResume: handle_resume(request.session_resume(), reply); break;
    case v1::ClientMessage::kSessionStatus: reply.set_ok(true); break;
    default:
      if (!is_session_request(request.body_case())) return pipeline_.handle(request, reply);
      handle_command(request, reply);
  }
  *reply.mutable_session() = recorder_->status();
  // A waiting session is what a status request shows before any session; a refused command's reply says only why.
  if (request.body_case() == v1::ClientMessage::kSessionStatus) fill_waiting(*reply.mutable_session());
}

void RecordingHost::handle_command(const v1::ClientMessage& request, v1::Reply& reply) {
  const auto* field = v1::ClientMessage::descriptor()->FindFieldByNumber(request.body_case());
  const std::string name = field ? field->name() : "request";
  if (!has_session_.load()) {
    set_error(reply, v1::ERROR_FAILED_PRECONDITION, name + ": no session (send session_start or session_resume first)");
    return;
  }
  const Nanos now = core::monotonic_now_ns();
  core::Status st = core::Ok{};
  switch (request.body_case()) {
    case v1::ClientMessage::kStartTrial: st = recorder_->start_trial(now); break;
    case v1::ClientMessage::kStopTrial: st = recorder_->stop_trial(now); break;
    case v1::ClientMessage::kSessionNext: st = recorder_->next(now); break;
    case v1::ClientMessage::kRedoTrial: st = recorder_->redo(now); break;
    case v1::ClientMessage::kAbortSession: st = recorder_->abort(now); break;
    case v1::ClientMessage::kSessionNote:
      if (request.session_note().text().empty()) {
        set_error(reply, v1::ERROR_INVALID_ARGUMENT, "session_note.text: required");
        return;
      }
      st = recorder_->note(request.session_note().text(), now);
      break;
    default: break;
  }
  if (!st) {
    set_error(reply, v1::ERROR_FAILED_PRECONDITION, name + ": " + st.error().message);
    return;
  }
  reply.set_ok(true);
}

void RecordingHost::handle_start(const v1::SessionStart& s, v1::Reply& reply) {
  if (recorder_->active()) {
    set_error(reply, v1::ERROR_FAILED_PRECONDITION,
              "session_start: session " + recorder_->status().session_id() + " is active (abort it first)");
    return;
  }
  const core::Subject& subject = options_.subject;
  if (!s.subject().empty() && s.subject() != subject.id) {
    auto other = load_request_subject("session_start.subject", s.subject());
    if (!other || other->id != subject.id) {
      set_error(reply, v1::ERROR_INVALID_ARGUMENT,
                "session_start.subject: '" + s.subject() + "' is neither the daemon's subject '" + subject.id +
                    "' (files.subject, which fusion calibrates with) nor a subject file with that id" +
                    (other ? "" : " (" + other.error().message + ")"));
      return;
    }
  }
  auto plan = session_plan(s, subject, options_.subject_path.empty() ? "" : read_text(options_.subject_path));
  if (!plan) return set_error(reply, v1::ERROR_INVALID_ARGUMENT, plan.error().message);
  const std::string dir = (fs::path(options_.clips_dir) / plan->session_id).string();
  std::error_code ec;
  fs::create_directories(options_.clips_dir, ec);
  if (ec) {
    return set_error(reply, v1::ERROR_FAILED_PRECONDITION,
                     "session_start: recorder.clips_dir " + options_.clips_dir + ": " + ec.message());
  }
  if (auto st = start(*plan, dir); !st) {
    return set_error(reply, v1::ERROR_FAILED_PRECONDITION, "session_start: " + dir + ": " + st.error().message);
  }
  reply.set_ok(true);
}

core::Status RecordingHost::start(const recorder::SessionPlan& plan, const std::string& dir) {
  if (auto st = recorder_->start(plan, dir, core::monotonic_now_ns()); !st) return st;
  has_session_.store(true);
  pipeline_.set_object(plan.object.name, {plan.object.center_m, plan.object.size_m, plan.object.margin_m});
  spdlog::info("session {} started in {}", plan.session_id, dir);
  return core::ok_status();
}

std::string RecordingHost::newest_resumable() const {
  const std::vector<WaitingSession> found = find_waiting_sessions(options_.clips_dir);
  return found.empty() ? "" : found.front().dir;
}

void RecordingHost::handle_resume(const v1::SessionResume& r, v1::Reply& reply) {
  if (recorder_->active()) {
    return set_error(reply, v1::ERROR_FAILED_PRECONDITION,
                     "session_resume: session " + recorder_->status().session_id() + " is active");
  }
  std::string dir;
  if (r.session_id().empty()) {
    dir = newest_resumable();
    if (dir.empty()) {
      return set_error(reply, v1::ERROR_FAILED_PRECONDITION,
                       "session_resume: no interrupted session under " + options_.clips_dir);
    }
  } else {
    if (!plain_name(r.session_id())) {
      return set_error(reply, v1::ERROR_INVALID_ARGUMENT, "session_resume.session_id: must be a plain name (no '/')");
    }
    dir = (fs::path(options_.clips_dir) / r.session_id()).string();
  }
  if (auto st = resume(dir); !st) {
    return set_error(reply, v1::ERROR_FAILED_PRECONDITION, "session_resume: " + dir + ": " + st.error().message);
  }
  reply.set_ok(true);
}

core::Status RecordingHost::resume(const std::string& dir) {
  if (auto st = recorder_->resume(dir, core::monotonic_now_ns()); !st) return st;
  has_session_.store(true);
  const v1::SessionStatus now = recorder_->status();
  spdlog::info("session {} resumed in {}{}", now.session_id(), dir,
               now.last_message().empty() ? "" : ": " + now.last_message());
  if (auto m = recorder_->manifest(); m.plan && m.plan->object_center_m.size() == 3 && m.plan->object_size_m.size() == 3) {
    const auto& c = m.plan->object_center_m;
    const auto& z = m.plan->object_size_m;
    pipeline_.set_object(m.object_name, {{c[0], c[1], c[2]}, {z[0], z[1], z[2]}, m.object_margin_m});
  }
  return core::ok_status();
}

void RecordingHost::fill_status(v1::ServerStatus& status) {
  pipeline_.fill_status(status);
  *status.mutable_session() = recorder_->status();
  fill_waiting(*status.mutable_session());
}

}  // namespace graspd::capture
