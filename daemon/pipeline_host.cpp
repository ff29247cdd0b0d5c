// PipelineHost: builds and starts graspd's capture pipeline from its configuration.
#include "daemon/pipeline_host.hpp"

#include "core/subject.hpp"

namespace graspd::daemon {

core::Result<std::unique_ptr<PipelineHost>> PipelineHost::start(const Config& config, Server& server,
                                                                 ControlRouter& router, capture::PipelineOptions options,
                                                                 capture::DeviceManagerOptions device_options,
                                                                 std::vector<std::pair<capture::Sink*, capture::SinkOptions>> sinks) {
  if (config.subject_path.empty()) {
    return core::make_error("files.subject: required to run the device pipeline (fusion needs the calibration)");
  }
  auto subject = core::load_subject(config.subject_path);
  if (!subject) return core::make_error("files.subject " + config.subject_path + ": " + subject.error().message);
  capture::CaptureOptions co;
  co.subject = std::move(*subject);
  co.subject_path = config.subject_path;
  co.tree_path = config.tree_path;
  co.tree_key = "files.tree";
  co.devices = config.devices;
  co.clips_dir = config.clips_dir;
  co.pipeline = std::move(options);
  co.device_options = std::move(device_options);
  co.sinks = std::move(sinks);
  auto capture = capture::Capture::start(std::move(co), server);
  if (!capture) return capture.error();
  std::unique_ptr<PipelineHost> host(new PipelineHost(router));
  host->capture_ = std::move(*capture);
  router.attach(&host->capture_->control());
  return host;
}

PipelineHost::~PipelineHost() {
  capture_->stop_devices();
  router_.attach(nullptr);
  capture_.reset();  // a running session is suspended (resumable) once the devices are quiet
}

}  // namespace graspd::daemon
