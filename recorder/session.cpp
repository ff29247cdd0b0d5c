// The session recorder: the operator's commands, the feeds, status and events (the rules: recorder/session.hpp).
#include "recorder/session.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <filesystem>

#include "recorder/clip_recover.hpp"
#include "recorder/session_impl.hpp"
#include "recorder/session_internal.hpp"

namespace graspd::recorder {
namespace {

using Kind = v1::SessionEvent;
constexpr std::string_view kNotUpdated = "session.json not updated: ";

}  // namespace

SessionRecorder::Impl::Impl(FileSystem& f, SessionRecorderOptions o)
    : fs(f), options(std::move(o)), trigger(), preroll() {}

void SessionRecorder::Impl::set_plan(SessionPlan p) {
  plan = std::move(p);
  trials = plan_trials(plan);
  trigger = MotionTrigger(plan.trigger);
  // The ring covers the pre-roll before the onset's first frame plus the hold that confirms the onset.
  preroll = PreRollBuffer(plan.trigger.pre_roll_ns + plan.trigger.onset_hold_ns + 100 * core::kNsPerMs);
}

void SessionRecorder::Impl::reset_session() {
  take.reset();  // only ever set while active, and active sessions are refused before this
  cursor.reset();
  last.reset();
  last_message.clear();
  last_status.clear();
  auto_paused = false;
  trigger.reset();
  preroll.clear();
}

void SessionRecorder::Impl::push_event(v1::SessionEvent::Kind kind, core::Nanos now_ns,
                                       std::optional<std::size_t> trial, const std::string& clip,
                                       const std::string& message) {
  v1::SessionEvent e;
  e.set_t_ns(now_ns);
  e.set_kind(kind);
  e.set_session_id(manifest.session_id);
  e.set_subject(plan.subject.id);
  e.set_object(plan.object.name);
  if (trial) {
    e.set_angle_deg(trials[*trial].angle_deg);
    e.set_attempt(trials[*trial].attempt);
    e.set_trial_id(trials[*trial].trial_id);
  }
  e.set_clip(clip);
  e.set_message(message);
  e.set_clips_done(clips_done());
  e.set_clips_total(static_cast<std::uint32_t>(trials.size()));
  events.push_back(std::move(e));
}

std::string SessionRecorder::Impl::reserve_path() const { return dir + "/" + std::string(kManifestFile) + ".reserve"; }

void SessionRecorder::Impl::hold_reserve() {
  if (std::filesystem::exists(reserve_path())) return;
  auto sink = fs.create(reserve_path());
  if (!sink) return;  // no reserve: a full disk may then keep an old session.json
  const std::vector<std::uint8_t> zeros(kManifestReserveBytes, 0);
  if (!(*sink)->write(zeros) || !(*sink)->sync()) (void)fs.remove(reserve_path());
  (void)(*sink)->close();
}

void SessionRecorder::Impl::save(core::Nanos now_ns) {
  manifest.state = state;
  core::Status st = save_manifest(fs, dir, manifest);
  if (!st && st.error().code == ENOSPC && std::filesystem::exists(reserve_path())) {
    // The disk filled (a take failed on it): give back the reserve so the manifest can still say so.
    (void)fs.remove(reserve_path());
    st = save_manifest(fs, dir, manifest);
  }
  if (st) {
    // Saved again: an earlier save's problem no longer holds.
    if (const auto at = last_message.find(kNotUpdated); at != std::string::npos) {
      last_message.erase(at >= 2 && last_message.compare(at - 2, 2, ". ") == 0 ? at - 2 : at);
    }
    return;
  }
  // A second sentence after what the command itself reports (a take's own failure stays first).
  const std::string problem = std::string(kNotUpdated) + st.error().message;
  if (last_message.find(problem) == std::string::npos) last_message += (last_message.empty() ? "" : ". ") + problem;
  push_event(Kind::TRIAL_FAILED, now_ns, cursor, "", problem);
}

std::optional<std::size_t> SessionRecorder::Impl::next_pending(std::size_t after) const {
  const std::size_t n = trials.size();
  for (std::size_t k = 1; k <= n; ++k) {
    const std::size_t j = (after + k) % n;
    if (manifest.trials[j].status == "pending") return j;
  }
  return std::nullopt;
}

std::optional<std::size_t> SessionRecorder::Impl::first_pending() const {
  for (std::size_t j = 0; j < trials.size(); ++j) {
    if (manifest.trials[j].status == "pending") return j;
  }
  return std::nullopt;
}

std::uint32_t SessionRecorder::Impl::clips_done() const {
  std::uint32_t n = 0;
  for (const auto& t : manifest.trials) n += t.status == "complete" ? 1 : 0;
  return n;
}

void SessionRecorder::Impl::advance_after(std::size_t trial, core::Nanos now_ns) {
  if (cursor && *cursor != trial) return;  // already moved on
  cursor = next_pending(trial);
  if (!cursor && state == "active") {
    state = "finished";
    push_event(Kind::SESSION_FINISHED, now_ns, std::nullopt, "",
               fmt::format("{} of {} trials complete", clips_done(), trials.size()));
  }
}

core::Status SessionRecorder::Impl::require_active(const char* command) const {
  if (state == "active") return core::ok_status();
  if (state.empty()) return core::make_error(fmt::format("session {}: no session started", command));
  return core::make_error(fmt::format("session {}: the session in {} is {}", command, dir, state));
}

SessionRecorder::SessionRecorder(FileSystem& fs, SessionEventSink on_event, SessionRecorderOptions options)
    : impl_(std::make_unique<Impl>(fs, std::move(options))), on_event_(std::move(on_event)) {}

SessionRecorder::~SessionRecorder() = default;

void SessionRecorder::emit(std::vector<v1::SessionEvent> events) {
  if (!on_event_) return;
  for (const auto& e : events) on_event_(e);
}

template <class F>
core::Status SessionRecorder::run(F&& command) {
  std::vector<v1::SessionEvent> out;
  core::Status result = core::ok_status();
  {
    std::lock_guard lock(mutex_);
    result = command(*impl_);
    out.swap(impl_->events);
  }
  emit(std::move(out));
  return result;
}

core::Status SessionRecorder::start(const SessionPlan& plan, const std::string& dir, core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (s.state == "active") return core::make_error("session start: a session is active in " + s.dir);
    if (auto v = validate_plan(plan); !v) return core::make_error("session start: " + v.error().message);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return core::make_error(fmt::format("session start: create {}: {}", dir, ec.message()), ec.value());
    if (std::filesystem::exists(dir + "/" + std::string(kManifestFile))) {
      return core::make_error("session start: " + dir + " already holds a session (use session resume)");
    }
    s.reset_session();
    s.dir = dir;
    s.set_plan(plan);
    s.manifest = SessionManifest{};
    s.manifest.session_id = plan.session_id.empty()
                                ? fmt::format("{}-{}-{}", plan.subject.id, plan.object.name, now_ns)
                                : plan.session_id;
    s.manifest.subject_id = plan.subject.id;
    s.manifest.object_name = plan.object.name;
    s.manifest.object_margin_m = plan.object.margin_m;
    s.manifest.plan = session_detail::to_manifest_plan(plan);
    for (const auto& t : s.trials) {
      s.manifest.trials.push_back({t.trial_id, "", static_cast<double>(t.angle_deg), t.attempt, "pending", 0, 0, ""});
    }
    s.state = "active";
    s.cursor = s.first_pending();
    s.hold_reserve();
    s.manifest.state = s.state;
    if (auto st = save_manifest(s.fs, dir, s.manifest); !st) {
      s.state.clear();
      return core::make_error("session start: " + st.error().message, st.error().code);
    }
    s.hold_reserve();
    s.push_event(Kind::SESSION_STARTED, now_ns, s.cursor, "", dir);
    return core::ok_status();
  });
}

core::Status SessionRecorder::resume(const std::string& dir, core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (s.state == "active") return core::make_error("session resume: a session is active in " + s.dir);
    auto m = load_manifest(dir);
    if (!m) return core::make_error("session resume: " + m.error().message);
    auto plan = session_detail::plan_from_manifest(*m);
    if (!plan) return core::make_error("session resume: " + dir + ": " + plan.error().message);
    if (m->state == "aborted") return core::make_error("session resume: the session in " + dir + " was aborted");
    s.reset_session();
    s.dir = dir;
    s.set_plan(std::move(*plan));
    if (m->trials.size() != s.trials.size()) {
      return core::make_error(fmt::format("session resume: {}: {} trials in the manifest, the plan makes {}", dir,
                                          m->trials.size(), s.trials.size()));
    }
    s.manifest = std::move(*m);
    for (std::size_t i = 0; i < s.trials.size(); ++i) s.trials[i] = {s.manifest.trials[i].trial_id,
        static_cast<int>(s.manifest.trials[i].angle_deg), s.manifest.trials[i].attempt};
    std::string recovered;
    for (auto& t : s.manifest.trials) {
      // A failed take (a full disk) kept as .clip.partial: made a final INCOMPLETE clip, so that its frames can be
      // read; the trial stays pending. A "failed" status (manifests before failed takes were retried) is pending.
      constexpr std::string_view kPartial = ".partial";
      if (t.status != "recording" && t.clip.ends_with(kPartial) && t.clip.size() > kPartial.size()) {
        const std::string clip = t.clip.substr(0, t.clip.size() - kPartial.size());
        std::string what;
        if (std::filesystem::exists(dir + "/" + t.clip) && !std::filesystem::exists(dir + "/" + clip)) {
          auto r = recover_clip_file(s.fs, dir + "/" + t.clip, dir + "/" + clip, /*remove_input=*/true);
          what = r ? fmt::format("failed take {} recovered as {} ({} frames)", t.clip, clip, r->recovery.frames)
                   : fmt::format("failed take {}: recovery failed: {}", t.clip, r.error().message);
        }
        // The final clip is there (made now, by an earlier resume whose save then failed, or by a writer whose
        // rename went through): the entry names it.
        if (std::filesystem::exists(dir + "/" + clip)) {
          if (what.empty()) what = fmt::format("failed take {} is {}", t.clip, clip);
          t.clip = clip;
        }
        if (!what.empty()) {
          t.message += (t.message.empty() ? "" : "; ") + what;
          recovered += (recovered.empty() ? "" : "; ") + what;
        }
      }
      if (t.status == "failed") {
        t.status = "pending";
        t.message = fmt::format("take {} failed{}; to be recorded again", t.clip,
                                t.message.empty() ? "" : " (" + t.message + ")");
        continue;
      }
      if (t.status != "recording") continue;
      const std::string final_path = dir + "/" + t.clip;
      const std::string partial = final_path + ".partial";
      std::string what = fmt::format("take {} interrupted", t.clip);
      if (std::filesystem::exists(partial)) {
        auto r = recover_clip_file(s.fs, partial, final_path, /*remove_input=*/true);
        if (r) {
          what += fmt::format(", recovered {} frames (incomplete)", r->recovery.frames);
        } else {
          what += ", recovery failed: " + r.error().message;
        }
      }
      t.status = "pending";
      t.message = what + "; to be recorded again";
      recovered += (recovered.empty() ? "" : "; ") + what;
    }
    s.state = "active";
    s.cursor = s.first_pending();
    s.hold_reserve();
    s.last_message = recovered;  // the reply to the resume says what became of the interrupted take
    s.push_event(Kind::SESSION_RESUMED, now_ns, s.cursor, "", recovered);
    if (!s.cursor) {
      s.state = "finished";
      s.push_event(Kind::SESSION_FINISHED, now_ns, std::nullopt, "", "no trial pending");
    }
    s.save(now_ns);
    return core::ok_status();
  });
}

core::Status SessionRecorder::start_trial(core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (auto a = s.require_active("start"); !a) return a;
    if (s.take) return core::make_error("session start: trial " + s.trials[s.take->trial].trial_id + " is running");
    if (!s.cursor) return core::make_error("session start: no trial pending");
    s.auto_paused = false;  // the operator's start: the motion trigger records again after it
    return s.begin_take(now_ns, std::nullopt);
  });
}

core::Status SessionRecorder::stop_trial(core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (!s.take) return core::make_error("session stop: no trial is running");
    const std::size_t i = s.close_take(now_ns, "", false);
    // A take that failed as it closed (its footer on a full disk) leaves its trial pending and current.
    const bool failed = s.manifest.trials[i].status == "pending";
    if (!failed) s.advance_after(i, now_ns);
    s.save(now_ns);
    return failed ? core::make_error(s.last_message) : core::ok_status();
  });
}

core::Status SessionRecorder::next(core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (auto a = s.require_active("next"); !a) return a;
    if (s.take) {
      const std::size_t i = s.close_take(now_ns, "", false);
      s.advance_after(i, now_ns);
    } else {
      if (!s.cursor) return core::make_error("session next: no trial pending");
      const auto n = s.next_pending(*s.cursor);
      if (!n || *n == *s.cursor) return core::make_error("session next: no other trial pending");
      s.cursor = n;
    }
    s.auto_paused = false;  // the operator moved on
    if (s.cursor) s.push_event(Kind::NEXT, now_ns, s.cursor, "", "");
    s.save(now_ns);
    return core::ok_status();
  });
}

core::Status SessionRecorder::redo(core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (s.state != "active" && s.state != "finished") return s.require_active("redo");
    std::size_t i = 0;
    if (s.take) {
      i = s.close_take(now_ns, "redone by the operator", true);
    } else {
      if (!s.last) return core::make_error("session redo: no trial recorded yet");
      i = *s.last;
      ManifestTrial& m = s.manifest.trials[i];
      // After a failed take the entry is already pending and says why: it stays as it is.
      if (m.status != "pending") m.message = fmt::format("take {} kept ({}); to be recorded again", m.clip, m.status);
      m.status = "pending";
    }
    s.manifest.trials[i].status = "pending";
    s.cursor = i;
    s.state = "active";
    s.auto_paused = false;
    s.push_event(Kind::TRIAL_REDONE, now_ns, i, s.manifest.trials[i].clip, s.manifest.trials[i].message);
    s.save(now_ns);
    return core::ok_status();
  });
}

core::Status SessionRecorder::note(const std::string& text, core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (s.state.empty()) return core::make_error("session note: no session started");
    std::optional<std::size_t> i;
    if (s.take) {
      i = s.take->trial;
      s.take->notes.push_back(text);
      s.append_event(v1::TRIAL_EVENT_NOTE, now_ns, text);
    } else if (s.last) {
      i = s.last;
      std::string& msg = s.manifest.trials[*i].message;
      msg += (msg.empty() ? "note: " : "; note: ") + text;
      s.save(now_ns);
    } else {
      return core::make_error("session note: no trial running or recorded yet");
    }
    s.push_event(Kind::NOTE_ADDED, now_ns, i, s.manifest.trials[*i].clip, text);
    return core::ok_status();
  });
}

core::Status SessionRecorder::abort(core::Nanos now_ns) {
  return run([&](Impl& s) -> core::Status {
    if (s.state.empty()) return core::make_error("session abort: no session started");
    if (s.take) s.close_take(now_ns, "session aborted by the operator", false);
    s.state = "aborted";
    s.cursor.reset();
    s.push_event(Kind::SESSION_ABORTED, now_ns, std::nullopt, "", "");
    s.save(now_ns);
    return core::ok_status();
  });
}

core::Status SessionRecorder::suspend(core::Nanos now_ns, const std::string& why) {
  return run([&](Impl& s) -> core::Status {
    if (s.state != "active" && s.state != "finished") return s.require_active("quit");
    if (s.take) s.cursor = s.close_take(now_ns, "interrupted: " + why, true);
    if (s.state == "active") s.state = "suspended";
    s.save(now_ns);
    return core::ok_status();
  });
}

void SessionRecorder::on_raw(const v1::RawChunk& raw, core::Nanos now_ns) {
  std::vector<v1::SessionEvent> out;
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    s.startup.on_raw(raw);  // devices start long before a session does
    if (s.state != "active") return;
    if (s.take) s.after_append(s.take->writer->append_raw(raw, now_ns), now_ns);
    else if (s.plan.auto_trigger) s.preroll.push_raw(raw, now_ns);
    out.swap(s.events);
  }
  emit(std::move(out));
}

void SessionRecorder::on_frame(const fusion::FusedFrame& frame, core::Nanos now_ns) {
  std::vector<v1::SessionEvent> out;
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    if (s.state != "active") return;
    s.feed_frame(frame, now_ns);
    out.swap(s.events);
  }
  emit(std::move(out));
}

void SessionRecorder::on_device_state(v1::ClipDevice device, bool live, const std::string& message,
                                      core::Nanos now_ns) {
  std::vector<v1::SessionEvent> out;
  {
    std::lock_guard lock(mutex_);
    impl_->startup.on_device_state(device, live, now_ns);
    impl_->device_change(device, live, message, now_ns);
    out.swap(impl_->events);
  }
  emit(std::move(out));
}

void SessionRecorder::on_device_status(const v1::DeviceStatus& status, core::Nanos now_ns) {
  v1::ClipDevice device = v1::CLIP_DEVICE_UNSPECIFIED;
  const std::string& k = status.kind().empty() ? status.device() : status.kind();
  if (k.find("glove") != std::string::npos) device = v1::CLIP_DEVICE_CYBERGLOVE;
  else if (k.find("gypsy") != std::string::npos || k.find("exo") != std::string::npos) device = v1::CLIP_DEVICE_GYPSY;
  if (device == v1::CLIP_DEVICE_UNSPECIFIED) return;
  on_device_state(device, status.state() == v1::DEVICE_STATE_CONNECTED, status.message(), now_ns);
}

void SessionRecorder::tick(core::Nanos now_ns) {
  std::vector<v1::SessionEvent> out;
  {
    std::lock_guard lock(mutex_);
    Impl& s = *impl_;
    if (s.take) s.after_append(s.take->writer->tick(now_ns), now_ns);
    if (s.take) s.manifest.trials[s.take->trial].frames = s.take->writer->frames();
    out.swap(s.events);
  }
  emit(std::move(out));
}

}  // namespace graspd::recorder
