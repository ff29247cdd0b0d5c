// RecordingHost: the capture pipeline's side of the guided recording session. It owns one recorder::SessionRecorder,
// feeds it the devices' raw chunks, the pipeline's recorded frames and the device state changes, answers the session control
// requests (Reply.session filled; errors with codes), publishes SessionEvents to STREAM_SESSION_EVENTS and fills
// ServerStatus.session. Every other control request goes on to the pipeline.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/subject.hpp"
#include "capture/device_config.hpp"
#include "capture/device_manager.hpp"
#include "capture/interfaces.hpp"
#include "capture/pipeline.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session.hpp"
#include "recorder/session_manifest.hpp"

namespace graspd::capture {

struct RecordingHostOptions {
  std::string clips_dir = "/var/lib/graspd/clips";  // [recorder] clips_dir: sessions go to <clips_dir>/<id>/
  core::Subject subject;                            // the daemon's subject (files.subject): fusion uses it
  std::string subject_path;                         // its file, copied into the plan
  std::vector<DeviceConfig> devices;                // described in every clip header
  core::Nanos tick_ns = 20 * core::kNsPerMs;        // SessionRecorder::tick period
  recorder::FileSystem* fs = nullptr;               // where clips and manifests go (null = the real files)
  std::string stop_reason = "graspd stopped";       // why a session running when the host goes is suspended
};

// A session in clips_dir that graspd did not finish: left "active" by a crash (kill -9, power) or "suspended"
// by a stop; found by a scan of <clips_dir>/*/session.json when the host is made.
struct WaitingSession {
  std::string id;       // the directory's name: what `graspctl session resume --daemon ID` takes
  std::string dir;
  recorder::SessionManifest manifest;
  // "left active (graspd did not stop it: a crash?), 0/2 complete, take S01-a00-t01.clip interrupted mid-trial"
  std::string summary;
};
std::vector<WaitingSession> find_waiting_sessions(const std::string& clips_dir);

// Contract:
// - SessionStart: subject "" or the daemon's subject (its id, or a file with that id); object name and
//   object_center / object_size required (the box also becomes the matcher's object); session_id "" =
//   <subject>-<object>-<UTC yyyymmddThhmmssZ>, else a plain name (no '/', not "." or ".."). Refused with
//   FAILED_PRECONDITION while a session is active, INVALID_ARGUMENT naming the field for a bad plan.
// - SessionResume: session_id names <clips_dir>/<id>; "" = the newest session.json there whose state is active
//   or suspended (left by a crash or a stop). NOT_FOUND-like cases answer FAILED_PRECONDITION naming the path.
// - StartTrial, StopTrial, SessionNext, RedoTrial, SessionNote, AbortSession: FAILED_PRECONDITION "no session"
//   before any SessionStart / SessionResume; the recorder's refusals (no trial running, ...) are
//   FAILED_PRECONDITION with its message; a note with no text is INVALID_ARGUMENT.
// - GetSessionStatus: always ok, Reply.session = the recorder's status (active false when none). Before any
//   session is started or resumed, a session waiting in clips_dir (the newest, found at start) is shown
//   instead: its id, dir and counts, active false, last_message "interrupted session waiting: ..." with how to
//   resume it. A resume's reply carries the recovery (last_message: "take ... interrupted, recovered N frames").
// - Logs: at start (warn) each waiting session and how to resume it; each failed take (warn: trial, file,
//   reason); the first take that records again after failed ones (info, with the free space).
// - Destroying the host suspends a running session (a running take closes INCOMPLETE, "interrupted: graspd
//   stopped"; resumable).
// - Start-up exchanges: the recorder keeps each device's latest one (recorder/startup_capture.hpp) and copies it
//   into every take, so the host must be fed from before the devices open (PipelineHost builds it before the
//   DeviceManager starts) and for the daemon's lifetime, session or not. Per device, on_raw and on_device_status
//   arrive on that device's own thread in the order they happened (the tap inside the read / write, the status
//   after the driver's start() returns), which is what keeps an exchange whole.
class RecordingHost final : public ControlHandler {
 public:
  RecordingHost(EventSink& sink, Pipeline& pipeline, RecordingHostOptions options);
  ~RecordingHost() override;
  RecordingHost(const RecordingHost&) = delete;
  RecordingHost& operator=(const RecordingHost&) = delete;

  // Feeds (any device thread).
  void on_raw(const RawChunk& chunk);
  void on_raw_record(const graspd::v1::RawChunk& chunk);  // a chunk already made a clip record (raw_chunk_record)
  void on_frame(const fusion::FusedFrame& frame);
  void on_device_status(const graspd::v1::DeviceStatus& status);

  // Starts the session `plan` (capture/session_plan.hpp) in dir, or resumes the one in dir; the object becomes the
  // pipeline's. What the SessionStart / SessionResume requests do once they have a plan or a directory, and what
  // graspctl's `session start|resume` runs.
  core::Status start(const recorder::SessionPlan& plan, const std::string& dir);
  core::Status resume(const std::string& dir);

  // ControlHandler (the server's thread): the session requests here, the rest to the pipeline.
  void handle(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply) override;
  void fill_status(graspd::v1::ServerStatus& status) override;

  recorder::SessionRecorder& recorder() { return *recorder_; }

 private:
  void handle_start(const graspd::v1::SessionStart& start, graspd::v1::Reply& reply);
  void handle_resume(const graspd::v1::SessionResume& resume, graspd::v1::Reply& reply);
  void handle_command(const graspd::v1::ClientMessage& request, graspd::v1::Reply& reply);
  std::string newest_resumable() const;
  void on_session_event(const graspd::v1::SessionEvent& event);  // logs, then publishes
  void fill_waiting(graspd::v1::SessionStatus& status) const;

  EventSink& sink_;
  Pipeline& pipeline_;
  RecordingHostOptions options_;
  std::unique_ptr<recorder::SessionRecorder> recorder_;
  std::atomic<bool> has_session_{false};
  std::vector<WaitingSession> waiting_;  // found at start; shown by status until a session starts or resumes
  std::mutex log_mutex_;
  std::uint32_t failed_takes_ = 0;       // since a take last started well (under log_mutex_)
  std::atomic<bool> stopping_{false};
  std::thread ticker_;
};

// The clip header's description of a configured device (kind → ClipDevice, selector, transport).
graspd::v1::ClipDeviceInfo clip_device_info(const DeviceConfig& device);
// A device manager chunk as the recorder's RawChunk.
graspd::v1::RawChunk raw_chunk_record(const RawChunk& chunk);

}  // namespace graspd::capture
