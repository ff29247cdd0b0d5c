// One take of a trial: the clip it writes, the pre-roll before an automatic start, device losses and gaps, the
// end (complete / incomplete / failed) and its entry in session.json.
#include <fmt/format.h>

#include <filesystem>

#include "recorder/session_impl.hpp"
#include "recorder/session_internal.hpp"

namespace graspd::recorder {
namespace {

using Kind = v1::SessionEvent;

std::string ms_text(core::Nanos ns) { return fmt::format("{:.0f} ms", static_cast<double>(ns) / 1e6); }
std::string s_text(core::Nanos ns) { return fmt::format("{:.3f} s", static_cast<double>(ns) / 1e9); }

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

}  // namespace

std::string SessionRecorder::Impl::choose_clip_name(const std::string& trial_id) const {
  namespace fs_ = std::filesystem;
  std::error_code ec;
  auto taken = [&](const std::string& name) {
    return fs_::exists(dir + "/" + name + ".clip", ec) || fs_::exists(dir + "/" + name + ".clip.partial", ec);
  };
  if (!taken(trial_id)) return trial_id;
  for (int take_no = 2;; ++take_no) {
    const std::string name = fmt::format("{}-r{}", trial_id, take_no);
    if (!taken(name)) return name;
  }
}

void SessionRecorder::Impl::append_event(v1::TrialEventKind kind, core::Nanos now_ns, const std::string& text,
                                         v1::ClipDevice device, core::Nanos gap_ns) {
  if (!take || take->writer->failed()) return;
  v1::TrialEvent ev;
  ev.set_kind(kind);
  ev.set_host_ns(now_ns);
  ev.set_text(text);
  ev.set_device(device);
  ev.set_gap_ns(gap_ns);
  after_append(take->writer->append_event(ev, now_ns), now_ns);
}

void SessionRecorder::Impl::after_append(const core::Status& st, core::Nanos now_ns) {
  if (!st && take) fail_take(now_ns, st.error());
}

std::vector<const StartupExchange*> SessionRecorder::Impl::startup_exchanges() const {
  std::vector<const StartupExchange*> out;
  for (const v1::ClipDevice d : {v1::CLIP_DEVICE_CYBERGLOVE, v1::CLIP_DEVICE_GYPSY}) {
    if (const auto& ex = startup.latest(d); ex && !ex->chunks.empty()) out.push_back(&*ex);
  }
  return out;
}

// The kept start-up exchanges right after the header, each chunk marked as a copy (RawChunk.startup).
void SessionRecorder::Impl::write_startup(const std::vector<const StartupExchange*>& exchanges, core::Nanos now_ns) {
  for (const StartupExchange* ex : exchanges) {
    for (const v1::RawChunk& c : ex->chunks) {
      if (!take) return;
      v1::RawChunk copy = c;
      copy.set_startup(true);
      after_append(take->writer->append_raw(copy, now_ns), now_ns);
    }
  }
}

core::Status SessionRecorder::Impl::begin_take(core::Nanos now_ns, std::optional<core::Nanos> pre_roll_since_ns) {
  const std::size_t i = *cursor;
  const PlannedTrial& trial = trials[i];
  hold_reserve();  // given back when a save hit a full disk: held again once there is room
  const std::string name = choose_clip_name(trial.trial_id);
  v1::ClipHeader header = session_detail::make_clip_header(plan, manifest.session_id, trial, name, options,
                                                           pre_roll_since_ns.value_or(now_ns));
  const std::vector<const StartupExchange*> exchanges = startup_exchanges();
  for (const StartupExchange* ex : exchanges) *header.add_startup() = startup_summary(*ex);
  auto writer = ClipWriter::open(fs, dir, name, header, now_ns, options.clip);
  ManifestTrial& m = manifest.trials[i];
  const std::string earlier = earlier_takes(m);
  if (!writer) {
    take_failed(i, existing_clip(name), "could not open the clip: " + writer.error().message, earlier, now_ns);
    return core::make_error(last_message, writer.error().code);
  }
  m.clip = name + ".clip";
  take = Take{std::move(*writer), i, name, now_ns, {}, {}, earlier};
  m.status = "recording";
  m.frames = 0;
  m.duration_ns = 0;
  m.message.clear();
  write_startup(exchanges, now_ns);
  std::vector<PreRollBuffer::Entry> before = pre_roll_since_ns ? preroll.take(*pre_roll_since_ns)
                                                               : std::vector<PreRollBuffer::Entry>{};
  preroll.clear();
  for (const auto& e : before) {
    if (!take) break;
    if (const auto* raw = std::get_if<v1::RawChunk>(&e.item)) after_append(take->writer->append_raw(*raw, now_ns), now_ns);
    else after_append(take->writer->append_frame(std::get<v1::ClipFrame>(e.item), now_ns), now_ns);
  }
  append_event(v1::TRIAL_EVENT_START, now_ns, pre_roll_since_ns ? "motion onset" : "operator");
  for (std::size_t d = 0; d < lost_since.size(); ++d) {
    if (!lost_since[d] || !take) continue;
    const auto dev = static_cast<v1::ClipDevice>(d);
    append_event(v1::TRIAL_EVENT_DEVICE_LOST, now_ns, "lost before the trial started", dev);
    take->faults.push_back(session_detail::device_name(dev) + " lost before the trial started");
  }
  if (!take) return core::make_error(last_message);  // the start-up copy or the start event failed it
  push_event(Kind::TRIAL_STARTED, now_ns, i, m.clip, pre_roll_since_ns ? "motion onset" : "");
  save(now_ns);
  return core::ok_status();
}

std::size_t SessionRecorder::Impl::close_take(core::Nanos now_ns, const std::string& forced_reason,
                                              bool back_to_pending) {
  Take& t = *take;
  const std::size_t i = t.trial;
  for (std::size_t d = 0; d < lost_since.size(); ++d) {
    if (lost_since[d]) {
      t.faults.push_back(session_detail::device_name(static_cast<v1::ClipDevice>(d)) +
                         " not back by the end of the trial");
    }
  }
  if (!forced_reason.empty()) t.faults.push_back(forced_reason);
  const bool incomplete = !t.faults.empty();
  const std::string reason = join(t.faults);
  append_event(v1::TRIAL_EVENT_STOP, now_ns, forced_reason.empty() ? "operator" : forced_reason);
  if (incomplete) append_event(v1::TRIAL_EVENT_INCOMPLETE, now_ns, reason);
  if (!take) return i;  // the stop failed the take
  auto done = t.writer->finish(incomplete ? v1::CLIP_STATUS_INCOMPLETE : v1::CLIP_STATUS_COMPLETE, reason, now_ns);
  if (!done) {
    fail_take(now_ns, done.error());
    return i;
  }
  ManifestTrial& m = manifest.trials[i];
  m.frames = t.writer->frames();
  m.duration_ns = now_ns - t.start_ns;
  std::vector<std::string> msg = t.faults;
  for (const auto& n : t.notes) msg.push_back("note: " + n);
  const std::string earlier = t.earlier.empty() ? "" : "earlier: " + t.earlier;
  m.message = join(msg);
  m.status = incomplete ? "incomplete" : "complete";
  const std::string clip = m.clip;
  take.reset();
  last = i;
  last_status = m.status;
  last_message = trials[i].trial_id + ": " + m.status + (m.message.empty() ? "" : " (" + m.message + ")");
  push_event(incomplete ? Kind::TRIAL_INCOMPLETE : Kind::TRIAL_STOPPED, now_ns, i, clip, m.message);
  if (!earlier.empty()) m.message += (m.message.empty() ? "" : "; ") + earlier;
  if (back_to_pending) {
    m.status = "pending";
    m.message = fmt::format("take {} kept, {}; to be recorded again", clip, reason) +
                (earlier.empty() ? "" : "; " + earlier);
  }
  return i;
}

void SessionRecorder::Impl::fail_take(core::Nanos now_ns, const core::Error& error) {
  Take t = std::move(*take);
  take.reset();
  const std::size_t i = t.trial;
  // A sticky-failed writer has already sealed what it could (a FAILED footer under the final name) or kept the
  // .partial; a writer that refused one record (too big to encode) is sealed FAILED here.
  auto sealed = t.writer->finish(v1::CLIP_STATUS_FAILED, error.message, now_ns);
  const std::string kept = sealed ? t.clip_name + ".clip"
                                  : std::filesystem::path(t.writer->kept_path()).filename().string();
  ManifestTrial& m = manifest.trials[i];
  m.frames = t.writer->frames();
  m.duration_ns = now_ns - t.start_ns;
  take_failed(i, kept, error.message, t.earlier, now_ns);
}

void SessionRecorder::Impl::take_failed(std::size_t i, const std::string& kept_clip, const std::string& reason,
                                        const std::string& earlier, core::Nanos now_ns) {
  ManifestTrial& m = manifest.trials[i];
  if (!kept_clip.empty()) m.clip = kept_clip;  // else the entry still names the trial's earlier take, if any
  m.status = "pending";
  m.message = (kept_clip.empty() ? "take failed before a file was written: " + reason
                                 : fmt::format("take {} failed (file kept): {}", kept_clip, reason)) +
              "; to be recorded again" + (earlier.empty() ? "" : "; earlier: " + earlier);
  last = i;
  last_status = "failed";
  last_message = trials[i].trial_id + ": failed: " + reason;
  if (plan.auto_trigger) {
    auto_paused = true;
    last_message += "; the motion trigger is paused: start the trial to retry it";
  }
  push_event(Kind::TRIAL_FAILED, now_ns, i, kept_clip, reason);
  cursor = i;  // stays current: the next start_trial retries it as a new take
  save(now_ns);
}

std::string SessionRecorder::Impl::existing_clip(const std::string& name) const {
  std::error_code ec;
  for (const std::string& file : {name + ".clip", name + ".clip.partial"}) {
    // An empty file (the header never reached the disk) holds nothing to keep.
    if (std::filesystem::exists(dir + "/" + file, ec) && std::filesystem::file_size(dir + "/" + file, ec) > 0) {
      return file;
    }
  }
  return "";
}

std::string SessionRecorder::Impl::earlier_takes(const ManifestTrial& m) {
  if (m.status != "pending" || m.clip.empty()) return "";
  if (m.message.empty()) return "take " + m.clip + " kept";
  std::string text = m.message;
  const std::string again = "; to be recorded again";
  if (const auto at = text.find(again); at != std::string::npos) text.erase(at, again.size());
  return text;
}

void SessionRecorder::Impl::device_change(v1::ClipDevice device, bool live, const std::string& message,
                                          core::Nanos now_ns) {
  const auto d = static_cast<std::size_t>(device);
  if (d >= lost_since.size()) return;
  const std::string name = session_detail::device_name(device);
  if (!live && !lost_since[d]) {
    lost_since[d] = now_ns;
    if (!take) return;
    append_event(v1::TRIAL_EVENT_DEVICE_LOST, now_ns, message, device);
    if (take) take->faults.push_back(fmt::format("{} lost at +{} ({})", name, s_text(now_ns - take->start_ns), message));
  } else if (live && lost_since[d]) {
    const core::Nanos gap_ns = now_ns - *lost_since[d];
    lost_since[d].reset();
    if (!take) return;
    append_event(v1::TRIAL_EVENT_DEVICE_BACK, now_ns, message, device);
    append_event(v1::TRIAL_EVENT_GAP, now_ns, name + " gap of " + ms_text(gap_ns), device, gap_ns);
    if (take) take->faults.push_back(fmt::format("{} back after {}", name, ms_text(gap_ns)));
  }
}

void SessionRecorder::Impl::feed_frame(const fusion::FusedFrame& frame, core::Nanos now_ns) {
  const v1::ClipFrame c = to_clip_frame(frame, plan.subject.glove.sensors);
  if (take) after_append(take->writer->append_frame(c, now_ns), now_ns);
  else if (plan.auto_trigger) preroll.push_frame(c, now_ns);
  if (!plan.auto_trigger || frame.stale) return;
  const MotionEdge edge = trigger.update(frame.t_ns, frame.wrist);
  if (edge == MotionEdge::onset && !take && cursor && !auto_paused) {
    (void)begin_take(now_ns, trigger.edge_ns() - plan.trigger.pre_roll_ns);
  } else if (edge == MotionEdge::offset && take) {
    const std::size_t i = close_take(now_ns, "", false);
    if (manifest.trials[i].status != "pending") advance_after(i, now_ns);  // a take failed at its close stays
    save(now_ns);
  }
}

}  // namespace graspd::recorder
