// Capture: builds and starts the capture pipeline and its sinks (capture.hpp).
#include "capture/capture.hpp"

namespace graspd::capture {

namespace v1 = graspd::v1;

// The front end's EventSink as a sink of the client streams.
class Capture::FrontEndSink final : public Sink {
 public:
  FrontEndSink(EventSink& inner, std::string name) : inner_(inner), name_(std::move(name)) {}
  std::string_view name() const override { return name_; }
  unsigned streams() const override { return kPredictions | kLiveFrames | kDeviceStatus | kSessionEvents; }
  void on_prediction(const v1::Prediction& p) override { inner_.publish(p); }
  void on_live_frame(const v1::FusedFrame& f) override { inner_.publish(f); }
  void on_device_status(const v1::DeviceStatus& s) override { inner_.publish(s); }
  void on_session_event(const v1::SessionEvent& e) override { inner_.publish(e); }

 private:
  EventSink& inner_;
  std::string name_;
};

// The recording host as a sink: recorded frames, the devices' raw chunks and their status, in order.
class Capture::RecorderSink final : public Sink {
 public:
  explicit RecorderSink(RecordingHost& host) : host_(host) {}
  std::string_view name() const override { return "recorder"; }
  unsigned streams() const override { return kRecordedFrames | kRawChunks | kDeviceStatus; }
  void on_recorded_frame(const fusion::FusedFrame& f) override { host_.on_frame(f); }
  void on_raw_chunk(const v1::RawChunk& c) override { host_.on_raw_record(c); }
  void on_device_status(const v1::DeviceStatus& s) override { host_.on_device_status(s); }

 private:
  RecordingHost& host_;
};

// The control requests of the recording host or the pipeline, and the sinks' status.
class Capture::Control final : public ControlHandler {
 public:
  Control(ControlHandler& inner, const SinkSet& sinks) : inner_(inner), sinks_(sinks) {}
  void handle(const v1::ClientMessage& request, v1::Reply& reply) override { inner_.handle(request, reply); }
  void fill_status(v1::ServerStatus& status) override {
    inner_.fill_status(status);
    for (v1::SinkStatus& s : sinks_.status()) *status.add_sinks() = std::move(s);
  }

 private:
  ControlHandler& inner_;
  const SinkSet& sinks_;
};

Capture::Capture() = default;

core::Result<std::unique_ptr<Capture>> Capture::start(CaptureOptions options, EventSink& sink) {
  std::unique_ptr<Capture> c(new Capture());
  c->front_end_ = std::make_unique<FrontEndSink>(sink, options.front_end_name);
  auto pipeline = Pipeline::create(c->sinks_, options.subject, options.pipeline);
  if (!pipeline) return pipeline.error();
  c->pipeline_ = std::move(*pipeline);
  if (!options.tree_path.empty()) {
    if (auto st = c->pipeline_->load_tree(options.tree_path); !st) {
      return core::make_error(options.tree_key + ": " + st.error().message);
    }
  }
  Pipeline* p = c->pipeline_.get();
  SinkSet* sinks = &c->sinks_;
  c->sinks_.attach(*c->front_end_, options.front_end);
  for (auto& [extra, extra_options] : options.sinks) c->sinks_.attach(*extra, extra_options);
  if (options.record) {
    RecordingHostOptions ro;
    ro.clips_dir = options.clips_dir;
    ro.subject = options.subject;
    ro.subject_path = options.subject_path;
    ro.devices = options.devices;
    ro.stop_reason = options.stop_reason;
    c->recording_ = std::make_unique<RecordingHost>(c->sinks_, *p, std::move(ro));
    c->recorder_sink_ = std::make_unique<RecorderSink>(*c->recording_);
    c->sinks_.attach(*c->recorder_sink_, options.recorder);
  }
  if (c->sinks_.wants(kRecordedFrames)) {
    p->set_frame_observer([sinks](const fusion::FusedFrame& f) { sinks->publish_recorded(f); });
  }
  c->control_ = std::make_unique<Control>(c->recording_ ? static_cast<ControlHandler&>(*c->recording_) : *p, c->sinks_);
  DeviceCallbacks cb;
  cb.on_glove = [p](const core::GloveSample& s) { p->on_glove(s); };
  cb.on_exo = [p](const core::ExoSample& s) { p->on_exo(s); };
  cb.on_status = [sinks](const v1::DeviceStatus& s) { sinks->publish(s); };
  if (c->sinks_.wants(kRawChunks)) {
    cb.on_raw = [sinks](const RawChunk& chunk) { sinks->publish_raw(raw_chunk_record(chunk)); };
  }
  c->devices_ = std::make_unique<DeviceManager>(options.devices, std::move(cb), std::move(options.device_options));
  if (auto st = c->devices_->start(); !st) return st.error();
  return c;
}

Capture::~Capture() {
  stop_devices();
  sinks_.drain();      // every recorded frame and chunk reaches the recorder before a running session is suspended
  recording_.reset();  // suspends a running session (its events still reach the front end)
  sinks_.stop();
}

void Capture::stop_devices() {
  if (devices_) devices_->stop();
}

ControlHandler& Capture::control() { return *control_; }

}  // namespace graspd::capture
