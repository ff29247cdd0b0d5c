// PipelineHost: graspd's pipeline as main() runs it — the subject and the tree from graspd.toml, the Pipeline
// behind the RecordingHost (the recording session) on the server's ControlRouter, the DeviceManager feeding both,
// device status published to clients and given to the session.
#pragma once

#include <memory>

#include "core/result.hpp"
#include "daemon/config.hpp"
#include "daemon/control.hpp"
#include "daemon/device_manager.hpp"
#include "daemon/pipeline.hpp"
#include "daemon/server.hpp"
#include "daemon/session_host.hpp"

namespace graspd::daemon {

class PipelineHost {
 public:
  // Needs files.subject (the Fuser calibrates with it). files.tree, when set, is loaded now; a tree that does not
  // load is an error (at start-up). Devices are opened on their own threads: absent ones are retried.
  static core::Result<std::unique_ptr<PipelineHost>> start(const Config& config, Server& server, ControlRouter& router,
                                                           PipelineOptions options = {},
                                                           DeviceManagerOptions device_options = {});
  ~PipelineHost();  // stops the devices and detaches from the router
  PipelineHost(const PipelineHost&) = delete;
  PipelineHost& operator=(const PipelineHost&) = delete;

  Pipeline& pipeline() { return *pipeline_; }
  DeviceManager& devices() { return *devices_; }
  RecordingHost& session() { return *session_; }

 private:
  PipelineHost(ControlRouter& router) : router_(router) {}
  ControlRouter& router_;
  std::unique_ptr<Pipeline> pipeline_;
  std::unique_ptr<RecordingHost> session_;
  std::unique_ptr<DeviceManager> devices_;
};

}  // namespace graspd::daemon
