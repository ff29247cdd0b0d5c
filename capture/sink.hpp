// The capture pipeline's sinks: where what the pipeline makes goes. graspd's socket server and the recorder are
// sinks; the web view, the XDF writer and an MQTT publisher plug in the same way (docs/capture-pipeline.md).
//
// Contract:
// - A sink takes the streams it names in streams(); only those are copied for it, and the pipeline runs no work
//   for a stream no sink takes (recorded frames: the second fuser; raw chunks).
// - Events come in the order the pipeline published them (per device, the order its thread saw them: a device's
//   raw chunks and its status changes stay in order).
// - A queued sink (the default) gets its events on a thread of its own, from a bounded queue: when the queue is
//   full the oldest event is dropped and counted, so a slow sink never stalls the devices or the other sinks.
//   Its callbacks may take as long as they like; they are never called concurrently.
// - An inline sink (SinkOptions::queued = false) is called on the publishing thread (a device's thread, or the
//   control thread for session events) and must not block: only a sink that is itself a bounded hand-off, like
//   the socket server (it serialises once and queues per client, by that client's policy), is attached inline,
//   so that live predictions pay no extra thread hop.
// - The status of every sink (queued, waiting, delivered, dropped) is in ServerStatus.sinks.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "capture/interfaces.hpp"
#include "core/time.hpp"
#include "fusion/fuser.hpp"
#include "graspd/v1/clip.pb.h"
#include "graspd/v1/graspd.pb.h"

namespace graspd::capture {

// The pipeline's streams, as bits of Sink::streams().
enum SinkStream : unsigned {
  kPredictions = 1u << 0,     // graspd.v1.Prediction, on the glove's thread
  kLiveFrames = 1u << 1,      // graspd.v1.FusedFrame as clients get it (fused at once)
  kDeviceStatus = 1u << 2,    // graspd.v1.DeviceStatus: state changes and the periodic health
  kSessionEvents = 1u << 3,   // graspd.v1.SessionEvent of the recording session
  kRecordedFrames = 1u << 4,  // fusion::FusedFrame by the recorded fusion policy (the arm waited for)
  kRawChunks = 1u << 5,       // graspd.v1.RawChunk: the devices' wire traffic, both ways, start-up included
};

class Sink {
 public:
  virtual ~Sink() = default;
  virtual std::string_view name() const = 0;  // in status and logs
  virtual unsigned streams() const = 0;       // SinkStream bits
  virtual void on_prediction(const graspd::v1::Prediction&) {}
  virtual void on_live_frame(const graspd::v1::FusedFrame&) {}
  virtual void on_device_status(const graspd::v1::DeviceStatus&) {}
  virtual void on_session_event(const graspd::v1::SessionEvent&) {}
  virtual void on_recorded_frame(const fusion::FusedFrame&) {}
  virtual void on_raw_chunk(const graspd::v1::RawChunk&) {}
};

struct SinkOptions {
  bool queued = true;          // false: inline (see the contract above)
  std::size_t capacity = 1024; // queued: events held at most before the oldest is dropped
  // queued: 0 = the sink's thread is woken for every event; > 0 = it takes what is queued every batch_ns (and at
  // once when the queue is half full), so publishing costs a device's thread no wake-up of another thread. For a
  // sink that may lag a little (the recorder: its clips are fsynced every 100 ms).
  core::Nanos batch_ns = 0;
};

// The pipeline's fan-out to its sinks. Attach every sink before the first publish; the set is an EventSink, so
// the pipeline and the recording host publish into it as into any front end's.
class SinkSet final : public EventSink {
 public:
  SinkSet();
  ~SinkSet() override;  // stop()
  SinkSet(const SinkSet&) = delete;
  SinkSet& operator=(const SinkSet&) = delete;

  void attach(Sink& sink, SinkOptions options = {});
  bool wants(SinkStream stream) const { return (streams_ & stream) != 0; }

  void publish(const graspd::v1::Prediction& prediction) override;
  void publish(const graspd::v1::FusedFrame& frame) override;
  void publish(const graspd::v1::DeviceStatus& status) override;
  void publish(const graspd::v1::SessionEvent& event) override;
  void publish_recorded(const fusion::FusedFrame& frame);
  void publish_raw(const graspd::v1::RawChunk& chunk);

  // Waits until every queued sink has taken what was published before the call (the devices are quiet: a
  // session is then suspended with every recorded frame in its take).
  void drain();
  // Ends the queued sinks' threads; what is still queued is dropped and counted.
  void stop();

  std::vector<graspd::v1::SinkStatus> status() const;

 private:
  struct Lane;
  template <class Event>
  void fan_out(SinkStream stream, const Event& event);

  std::vector<std::unique_ptr<Lane>> lanes_;
  unsigned streams_ = 0;
};

}  // namespace graspd::capture
