// The session recorder's state and its take-level steps (open a clip, append, close, fail). Internal to
// recorder/session*.cpp; every function here runs under SessionRecorder's lock.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "recorder/session.hpp"
#include "recorder/startup_capture.hpp"

namespace graspd::recorder {

struct SessionRecorder::Impl {
  struct Take {
    std::unique_ptr<ClipWriter> writer;
    std::size_t trial = 0;            // index into trials
    std::string clip_name;            // without .clip
    core::Nanos start_ns = 0;
    std::vector<std::string> faults;  // device losses: why the take is incomplete
    std::vector<std::string> notes;
    std::string earlier;              // the trial's earlier kept takes, as the manifest said ("" = none)
  };

  Impl(FileSystem& fs, SessionRecorderOptions options);

  FileSystem& fs;
  SessionRecorderOptions options;
  std::string dir;
  std::string state;  // "" (no session) | active | suspended | finished | aborted
  SessionPlan plan;
  SessionManifest manifest;           // manifest.trials[i] is trials[i]
  std::vector<PlannedTrial> trials;
  std::optional<std::size_t> cursor;  // the current trial
  std::optional<std::size_t> last;    // the trial recorded last
  std::optional<Take> take;
  std::array<std::optional<core::Nanos>, 3> lost_since;  // indexed by ClipDevice
  MotionTrigger trigger;
  PreRollBuffer preroll;
  StartupCapture startup;  // fed every raw chunk and device change, session or not; copied into every take
  std::string last_message;
  std::string last_status;  // how the last take ended (complete | incomplete | failed), even once it is pending
  // A take failed with the motion trigger on: it starts no take until the operator's start, next or redo (a disk
  // that stays full would otherwise make a failed take at every reach).
  bool auto_paused = false;
  std::vector<v1::SessionEvent> events;  // emitted once the lock is released

  // Session-level helpers.
  void set_plan(SessionPlan p);
  void reset_session();  // before a start / resume replaces a finished, aborted or suspended session
  void push_event(v1::SessionEvent::Kind kind, core::Nanos now_ns, std::optional<std::size_t> trial,
                  const std::string& clip, const std::string& message);
  // session.json.reserve: kManifestReserveBytes held on disk so that a full disk still lets the manifest say
  // which take failed (given back, then the save retried, on ENOSPC).
  static constexpr std::size_t kManifestReserveBytes = 64 * 1024;
  std::string reserve_path() const;
  void hold_reserve();
  void save(core::Nanos now_ns);  // session.json; a failure is kept in last_message and reported in an event
  std::optional<std::size_t> next_pending(std::size_t after) const;
  std::optional<std::size_t> first_pending() const;
  std::uint32_t clips_done() const;
  void advance_after(std::size_t trial, core::Nanos now_ns);  // cursor on; SESSION_FINISHED when none pending
  core::Status require_active(const char* command) const;

  // Take-level steps.
  std::string choose_clip_name(const std::string& trial_id) const;
  core::Status begin_take(core::Nanos now_ns, std::optional<core::Nanos> pre_roll_since_ns);
  std::vector<const StartupExchange*> startup_exchanges() const;  // the kept ones, glove first
  void write_startup(const std::vector<const StartupExchange*>& exchanges, core::Nanos now_ns);
  // Closes the running take. forced_reason non-empty: INCOMPLETE with that reason whatever happened;
  // back_to_pending: the trial is to be recorded again (redo, suspend). Returns the trial's index.
  std::size_t close_take(core::Nanos now_ns, const std::string& forced_reason, bool back_to_pending);
  void fail_take(core::Nanos now_ns, const core::Error& error);
  // A take that failed: its trial back to pending and current, the kept file (or none) and why in the manifest.
  void take_failed(std::size_t trial, const std::string& kept_clip, const std::string& reason,
                   const std::string& earlier, core::Nanos now_ns);
  std::string existing_clip(const std::string& name) const;  // <name>.clip, else .clip.partial, else ""
  // What a pending trial's manifest entry says about its earlier kept take(s) ("" = none): carried into the
  // next take's message.
  static std::string earlier_takes(const ManifestTrial& m);
  void append_event(v1::TrialEventKind kind, core::Nanos now_ns, const std::string& text,
                    v1::ClipDevice device = v1::CLIP_DEVICE_UNSPECIFIED, core::Nanos gap_ns = 0);
  void after_append(const core::Status& st, core::Nanos now_ns);  // a write error fails the take
  void device_change(v1::ClipDevice device, bool live, const std::string& message, core::Nanos now_ns);
  void feed_frame(const fusion::FusedFrame& frame, core::Nanos now_ns);
};

}  // namespace graspd::recorder
