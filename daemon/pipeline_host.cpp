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
  DeviceCallbacks cb;
  Pipeline* p = host->pipeline_.get();
  cb.on_glove = [p](const core::GloveSample& s) { p->on_glove(s); };
  cb.on_exo = [p](const core::ExoSample& s) { p->on_exo(s); };
  cb.on_status = [&server](const graspd::v1::DeviceStatus& s) { server.publish(s); };
  host->devices_ = std::make_unique<DeviceManager>(config.devices, std::move(cb), std::move(device_options));
  if (auto st = host->devices_->start(); !st) return st.error();
  router.attach(p);
  return host;
}

PipelineHost::~PipelineHost() {
  if (devices_) devices_->stop();
  router_.attach(nullptr);
}

}  // namespace graspd::daemon
