// PipelineHost: graspd's capture pipeline (capture/capture.hpp) as main() runs it — the subject, the tree, the
// devices and the clips directory from graspd.toml, publishing to the server (and to the sinks main() adds: the
// MQTT publisher when [mqtt] is on), and its control requests (the recording session's, then the pipeline's) on
// the server's ControlRouter.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "capture/capture.hpp"
#include "core/result.hpp"
#include "daemon/config.hpp"
#include "daemon/control.hpp"
#include "daemon/server.hpp"

namespace graspd::daemon {

class PipelineHost {
 public:
  // Needs files.subject (the Fuser calibrates with it). files.tree, when set, is loaded now; a tree that does not
  // load is an error (at start-up). Devices are opened on their own threads: absent ones are retried.
  // `sinks`: more sinks than the server, each outliving the host.
  static core::Result<std::unique_ptr<PipelineHost>> start(const Config& config, Server& server, ControlRouter& router,
                                                           capture::PipelineOptions options = {},
                                                           capture::DeviceManagerOptions device_options = {},
                                                           std::vector<std::pair<capture::Sink*, capture::SinkOptions>> sinks = {});
  ~PipelineHost();  // stops the devices and detaches from the router
  PipelineHost(const PipelineHost&) = delete;
  PipelineHost& operator=(const PipelineHost&) = delete;

  capture::Pipeline& pipeline() { return capture_->pipeline(); }
  capture::DeviceManager& devices() { return capture_->devices(); }
  capture::RecordingHost& session() { return *capture_->recording(); }
  capture::SinkSet& sinks() { return capture_->sinks(); }

 private:
  PipelineHost(ControlRouter& router) : router_(router) {}
  ControlRouter& router_;
  std::unique_ptr<capture::Capture> capture_;
};

}  // namespace graspd::daemon
