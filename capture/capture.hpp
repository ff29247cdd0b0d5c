// Capture: the whole capture pipeline as a front end runs it (graspd's PipelineHost, graspctl's `session`): the
// device manager feeding the pipeline (fusion by the one policy, the live matcher when a tree is loaded) and its
// sinks (sink.hpp): the front end's EventSink (graspd's socket server, inline; graspctl's prompt) and the
// recording host (queued), which is fed from before the devices open.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "capture/device_config.hpp"
#include "capture/device_manager.hpp"
#include "capture/interfaces.hpp"
#include "capture/pipeline.hpp"
#include "capture/recording_host.hpp"
#include "capture/sink.hpp"
#include "core/result.hpp"
#include "core/subject.hpp"

namespace graspd::capture {

struct CaptureOptions {
  core::Subject subject;              // fusion's calibration
  std::string subject_path;           // its file ("" = none), copied into session plans
  std::string tree_path;              // "" = no tree: frames, no predictions until one is loaded
  std::string tree_key = "tree";      // names tree_path in errors ("files.tree")
  std::vector<DeviceConfig> devices;
  bool record = true;                 // run the recording host (sessions, recorded frames)
  std::string clips_dir;              // the recording host's <clips_dir>/<session id>/ (graspd's sessions)
  std::string stop_reason = "graspd stopped";  // why a running session is suspended when the capture ends
  std::string front_end_name = "clients";      // the front end's sink in ServerStatus.sinks
  SinkOptions front_end = {false, 0};          // inline: graspd's server is itself a bounded hand-off
  SinkOptions recorder = {true, 8192, 10 * core::kNsPerMs};  // about 20 s of both devices' events, every 10 ms
  // More sinks (graspd's MQTT publisher), attached after the front end and before the devices start; each must
  // outlive the capture.
  std::vector<std::pair<Sink*, SinkOptions>> sinks;
  PipelineOptions pipeline;
  DeviceManagerOptions device_options;
};

class Capture {
 public:
  // Loads the tree (an error when it does not load), builds the pipeline and the recording host, then starts the
  // devices on their own threads (absent ones are retried).
  static core::Result<std::unique_ptr<Capture>> start(CaptureOptions options, EventSink& sink);
  ~Capture();  // stops the devices, then a running session is suspended (resumable)
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;

  void stop_devices();
  Pipeline& pipeline() { return *pipeline_; }
  DeviceManager& devices() { return *devices_; }
  RecordingHost* recording() { return recording_.get(); }  // null when options.record is false
  SinkSet& sinks() { return sinks_; }
  // The control requests: the recording host's (then the pipeline's), or the pipeline's alone; status adds the
  // sinks'.
  ControlHandler& control();

 private:
  class Control;
  class FrontEndSink;
  class RecorderSink;
  Capture();
  SinkSet sinks_;  // first: the pipeline, the recording host and the devices publish into it until they are gone
  std::unique_ptr<FrontEndSink> front_end_;
  std::unique_ptr<RecorderSink> recorder_sink_;
  std::unique_ptr<Control> control_;
  std::unique_ptr<Pipeline> pipeline_;
  std::unique_ptr<RecordingHost> recording_;
  std::unique_ptr<DeviceManager> devices_;
};

}  // namespace graspd::capture
