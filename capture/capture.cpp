// Capture: builds and starts the capture pipeline (capture.hpp).
#include "capture/capture.hpp"

namespace graspd::capture {

core::Result<std::unique_ptr<Capture>> Capture::start(CaptureOptions options, EventSink& sink) {
  auto pipeline = Pipeline::create(sink, options.subject, options.pipeline);
  if (!pipeline) return pipeline.error();
  std::unique_ptr<Capture> c(new Capture(sink));
  c->pipeline_ = std::move(*pipeline);
  if (!options.tree_path.empty()) {
    if (auto st = c->pipeline_->load_tree(options.tree_path); !st) {
      return core::make_error(options.tree_key + ": " + st.error().message);
    }
  }
  Pipeline* p = c->pipeline_.get();
  RecordingHost* recording = nullptr;
  if (options.record) {
    RecordingHostOptions ro;
    ro.clips_dir = options.clips_dir;
    ro.subject = options.subject;
    ro.subject_path = options.subject_path;
    ro.devices = options.devices;
    ro.stop_reason = options.stop_reason;
    c->recording_ = std::make_unique<RecordingHost>(sink, *p, std::move(ro));
    recording = c->recording_.get();
    p->set_frame_observer([recording](const fusion::FusedFrame& f) { recording->on_frame(f); });
  }
  DeviceCallbacks cb;
  cb.on_glove = [p](const core::GloveSample& s) { p->on_glove(s); };
  cb.on_exo = [p](const core::ExoSample& s) { p->on_exo(s); };
  cb.on_status = [&sink, recording](const graspd::v1::DeviceStatus& s) {
    sink.publish(s);
    if (recording) recording->on_device_status(s);
  };
  if (recording) cb.on_raw = [recording](const RawChunk& chunk) { recording->on_raw(chunk); };
  c->devices_ = std::make_unique<DeviceManager>(options.devices, std::move(cb), std::move(options.device_options));
  if (auto st = c->devices_->start(); !st) return st.error();
  return c;
}

Capture::~Capture() {
  stop_devices();
  recording_.reset();  // a running session is suspended once the devices are quiet
}

void Capture::stop_devices() {
  if (devices_) devices_->stop();
}

ControlHandler& Capture::control() {
  if (recording_) return *recording_;
  return *pipeline_;
}

}  // namespace graspd::capture
