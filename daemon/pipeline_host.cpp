// PipelineHost: builds and starts graspd's pipeline from its configuration.
#include "daemon/pipeline_host.hpp"

#include "core/subject.hpp"

namespace graspd::daemon {

core::Result<std::unique_ptr<PipelineHost>> PipelineHost::start(const Config& config, Server& server,
                                                                 ControlRouter& router, PipelineOptions options,
                                                                 DeviceManagerOptions device_options) {
  if (config.subject_path.empty()) {
    return core::make_error("files.subject: required to run the device pipeline (fusion needs the calibration)");
  }
  auto subject = core::load_subject(config.subject_path);
  if (!subject) return core::make_error("files.subject " + config.subject_path + ": " + subject.error().message);
  auto pipeline = Pipeline::create(server, *subject, options);
  if (!pipeline) return pipeline.error();
  std::unique_ptr<PipelineHost> host(new PipelineHost(router));
  host->pipeline_ = std::move(*pipeline);
  if (!config.tree_path.empty()) {
    if (auto st = host->pipeline_->load_tree(config.tree_path); !st) {
      return core::make_error("files.tree: " + st.error().message);
    }
  }
  RecordingHostOptions so;
  so.clips_dir = config.clips_dir;
  so.subject = *subject;
  so.subject_path = config.subject_path;
  so.devices = config.devices;
  host->session_ = std::make_unique<RecordingHost>(server, *host->pipeline_, std::move(so));
  RecordingHost* session = host->session_.get();
  Pipeline* p = host->pipeline_.get();
  p->set_frame_observer([session](const fusion::FusedFrame& f) { session->on_frame(f); });
  DeviceCallbacks cb;
  cb.on_glove = [p](const core::GloveSample& s) { p->on_glove(s); };
  cb.on_exo = [p](const core::ExoSample& s) { p->on_exo(s); };
  cb.on_status = [&server, session](const graspd::v1::DeviceStatus& s) {
    server.publish(s);
    session->on_device_status(s);
  };
  cb.on_raw = [session](const RawChunk& c) { session->on_raw(c); };
  host->devices_ = std::make_unique<DeviceManager>(config.devices, std::move(cb), std::move(device_options));
  if (auto st = host->devices_->start(); !st) return st.error();
  router.attach(session);
  return host;
}

PipelineHost::~PipelineHost() {
  if (devices_) devices_->stop();
  router_.attach(nullptr);
  session_.reset();  // a running session is suspended (resumable) once the devices are quiet
}

}  // namespace graspd::daemon
