// The guided recording session: a plan (subject, object, angles × attempts, in order or shuffled by a recorded
// seed) and a thread-safe SessionRecorder that is fed device bytes, fused frames and device state changes and is
// commanded by the operator (start / start_trial / stop_trial / next / redo / note / abort / suspend / resume).
// It writes one clip per take with ClipWriter, keeps <dir>/session.json current at every state change, and
// reports what happens as v1::SessionEvent (shaped so the daemon can publish them unchanged). Pure of device I/O:
// time is an argument and files go through recorder::FileSystem.
//
// The trial rules (also in recorder/CLIP_FORMAT.md, "Sessions"):
// - The cursor is the current trial: the first pending trial in plan order at or after the last one recorded
//   (skipped trials come round again once the end is reached).
// - start_trial opens a clip for the current trial; stop_trial closes it COMPLETE, or INCOMPLETE when a device
//   was lost during it (DEVICE_LOST, DEVICE_BACK and GAP events are in the clip; the manifest says why), and
//   moves the cursor on. A write error (ENOSPC, EIO) ends the take FAILED at once, earlier clips untouched;
//   its file is kept (sealed as a FAILED .clip, else the .partial) and named in the manifest, and the trial goes
//   back to pending and stays current, so the next start_trial retries it as a new take (<trial>-rN).
// - redo makes the last recorded trial current again (a running take is closed INCOMPLETE first); its next take
//   is a new clip, <trial>-r2, -r3, ...: earlier takes are never overwritten.
// - next skips the current trial (a running take is stopped as by stop_trial).
// - suspend (the operator's quit) and a crash both leave the session resumable. resume(dir) recovers a take left
//   as .clip.partial into an INCOMPLETE clip (kept), puts that trial back to pending, and continues at the first
//   pending trial; finished trials (complete, incomplete) are not redone unless the operator says redo.
// - Each take's manifest entry names the trial's earlier kept takes ("earlier: take ... failed ...").
// - session.json.reserve (64 KiB) is held on disk at start, resume and before each take (when space allows) and
//   given back when a save hits ENOSPC, so a full disk still lets the manifest say which take failed.
// - The session is finished when no trial is pending; redo still works after that.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "core/subject.hpp"
#include "core/time.hpp"
#include "fusion/fuser.hpp"
#include "graspd/v1/clip.pb.h"
#include "graspd/v1/graspd.pb.h"
#include "recorder/clip_frame.hpp"  // to_clip_frame: the frames a take stores
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/motion_trigger.hpp"
#include "recorder/session_manifest.hpp"

namespace graspd::recorder {

struct SessionObject {
  std::string name;
  core::Vec3 center_m;  // lab frame, metres
  core::Vec3 size_m;    // axis-aligned box edges, metres
  double margin_m = 0.0;  // grasp margin, metres (>= 0): the matcher's zones use the box grown by it on every side
};

struct SessionPlan {
  std::string session_id;          // "" = <subject>-<object>-<start time in ns>
  core::Subject subject;           // id and calibration, copied into every clip header
  std::string subject_toml;        // the subject file's text ("" = format_subject(subject))
  SessionObject object;
  std::vector<int> angles_deg = {0, 30, 60, 90};
  std::uint32_t attempts = 10;     // per angle
  bool shuffle = false;            // trial order shuffled from seed (recorded in the manifest)
  std::uint64_t seed = 0;
  bool auto_trigger = false;       // trials start and stop on motion onset / offset
  MotionTriggerOptions trigger;
};

struct PlannedTrial {
  std::string trial_id;  // "S01-a30-t04"
  int angle_deg = 0;
  std::uint32_t attempt = 0;  // 1-based
};

// "S01-a30-t04": subject, angle in degrees, attempt (two digits at least).
std::string make_trial_id(const std::string& subject_id, int angle_deg, std::uint32_t attempt);
// Angles × attempts, angle-major; shuffled deterministically from plan.seed when plan.shuffle.
std::vector<PlannedTrial> plan_trials(const SessionPlan& plan);
// Checks angles, attempts, subject and object; errors name the field.
core::Status validate_plan(const SessionPlan& plan);

// The subject file's calibration as the clip header records it.
void fill_clip_calibration(const core::Subject& subject, v1::ClipCalibration& calibration);

struct SessionRecorderOptions {
  ClipWriterOptions clip;
  std::vector<v1::ClipDeviceInfo> devices;  // written into every clip header
  std::optional<core::Nanos> fuse_delay_ns; // the frames' wait for the arm, written into every clip header
  std::string software_version;             // "" = core::kVersion
};

using SessionEventSink = std::function<void(const v1::SessionEvent&)>;

class SessionRecorder {
 public:
  // on_event is called after the recorder's lock is released, in order, on the thread of the call that caused
  // it (a command or a feed); it may call back into the recorder.
  SessionRecorder(FileSystem& fs, SessionEventSink on_event, SessionRecorderOptions options = {});
  ~SessionRecorder();  // a running take is left as .partial (as a crash would); see suspend()
  SessionRecorder(const SessionRecorder&) = delete;
  SessionRecorder& operator=(const SessionRecorder&) = delete;

  // Creates dir (must not hold a session.json), writes the manifest with every planned trial pending. Refused
  // while a session is active; a finished, aborted or suspended one is replaced (one recorder, many sessions).
  core::Status start(const SessionPlan& plan, const std::string& dir, core::Nanos now_ns);
  // Continues the session in dir (see the rules above); refused while one is active. devices/options come from
  // the constructor.
  core::Status resume(const std::string& dir, core::Nanos now_ns);

  core::Status start_trial(core::Nanos now_ns);
  core::Status stop_trial(core::Nanos now_ns);
  core::Status next(core::Nanos now_ns);
  core::Status redo(core::Nanos now_ns);
  core::Status note(const std::string& text, core::Nanos now_ns);  // running take, else the last recorded one
  core::Status abort(core::Nanos now_ns);    // a running take closes INCOMPLETE; the session ends, aborted
  // The operator quits (or graspd stops): a running take closes INCOMPLETE, "interrupted: <why>", and its
  // trial goes back to pending; the session stays resumable.
  core::Status suspend(core::Nanos now_ns, const std::string& why = "the operator quit");

  // Feeds, in arrival order; cheap when no take is running (the pre-roll ring only). Errors of the clip file are
  // not returned here: they fail the take (TRIAL_FAILED event).
  void on_raw(const v1::RawChunk& raw, core::Nanos now_ns);
  void on_frame(const fusion::FusedFrame& frame, core::Nanos now_ns);
  // live = false: the device was lost (DEVICE_LOST); true again: DEVICE_BACK and GAP with gap_ns.
  void on_device_state(v1::ClipDevice device, bool live, const std::string& message, core::Nanos now_ns);
  // The daemon's DeviceStatus: kind "cyberglove" | "gypsy"; CONNECTED is live, LOST / RECONNECTING / OFFLINE not.
  void on_device_status(const v1::DeviceStatus& status, core::Nanos now_ns);
  // Keeps the clip's sync bound while no data arrives; call it every few tens of ms.
  void tick(core::Nanos now_ns);

  v1::SessionStatus status() const;
  SessionManifest manifest() const;
  bool active() const;             // started or resumed, not finished / aborted / suspended
  bool trial_running() const;
  std::string session_dir() const;
  std::optional<PlannedTrial> current_trial() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  mutable std::mutex mutex_;
  SessionEventSink on_event_;
  void emit(std::vector<v1::SessionEvent> events);  // outside the lock
  template <class F>
  core::Status run(F&& command);  // command(Impl&) under the lock, then its events
};

}  // namespace graspd::recorder
