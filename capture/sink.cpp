// SinkSet: the pipeline's fan-out, one bounded drop-oldest queue and thread per queued sink (sink.hpp).
#include "capture/sink.hpp"

#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <variant>

#include "capture/thread_name.hpp"

namespace graspd::capture {

namespace v1 = graspd::v1;

namespace {

using Event = std::variant<v1::Prediction, v1::FusedFrame, v1::DeviceStatus, v1::SessionEvent, fusion::FusedFrame,
                           v1::RawChunk>;

void deliver(Sink& sink, const v1::Prediction& e) { sink.on_prediction(e); }
void deliver(Sink& sink, const v1::FusedFrame& e) { sink.on_live_frame(e); }
void deliver(Sink& sink, const v1::DeviceStatus& e) { sink.on_device_status(e); }
void deliver(Sink& sink, const v1::SessionEvent& e) { sink.on_session_event(e); }
void deliver(Sink& sink, const fusion::FusedFrame& e) { sink.on_recorded_frame(e); }
void deliver(Sink& sink, const v1::RawChunk& e) { sink.on_raw_chunk(e); }

}  // namespace

struct SinkSet::Lane {
  Lane(Sink& s, SinkOptions o) : sink(s), options(o) {
    if (options.capacity == 0) options.capacity = 1;
  }
  Sink& sink;
  SinkOptions options;
  mutable std::mutex mu;
  std::condition_variable ready;  // an event or the stop
  std::condition_variable idle;   // the queue ran empty
  std::deque<Event> queue;
  bool busy = false;              // the thread is inside a callback
  bool stopping = false;
  bool draining = false;          // drain() waits: a batching thread takes the queue at once
  std::uint64_t delivered = 0, dropped = 0;  // under mu for queued lanes; the publishing threads' for inline ones
  std::thread thread;

  template <class E>
  void push(const E& event) {
    if (!options.queued) {
      deliver(sink, event);
      std::lock_guard lock(mu);
      ++delivered;
      return;
    }
    {
      std::lock_guard lock(mu);
      if (stopping) {
        ++dropped;
        return;
      }
      if (queue.size() >= options.capacity) {
        queue.pop_front();
        ++dropped;
      }
      queue.emplace_back(std::in_place_type<E>, event);
      if (options.batch_ns > 0 && queue.size() < options.capacity / 2) return;  // the thread comes by itself
    }
    ready.notify_one();
  }

  void run() {
    name_this_thread("sink " + std::string(sink.name()));
    std::unique_lock lock(mu);
    while (true) {
      if (options.batch_ns > 0) {
        ready.wait_for(lock, std::chrono::nanoseconds(options.batch_ns),
                       [this] { return stopping || draining || queue.size() >= options.capacity / 2; });
      } else {
        ready.wait(lock, [this] { return stopping || draining || !queue.empty(); });
      }
      while (!stopping && !queue.empty()) {
        Event e = std::move(queue.front());
        queue.pop_front();
        busy = true;
        lock.unlock();
        std::visit([this](const auto& ev) { deliver(sink, ev); }, e);
        lock.lock();
        busy = false;
        ++delivered;
      }
      if (stopping) break;
      draining = false;
      idle.notify_all();
    }
    dropped += queue.size();
    queue.clear();
    idle.notify_all();
  }
};

SinkSet::SinkSet() = default;

SinkSet::~SinkSet() { stop(); }

void SinkSet::attach(Sink& sink, SinkOptions options) {
  auto lane = std::make_unique<Lane>(sink, options);
  Lane* raw = lane.get();
  if (options.queued) raw->thread = std::thread([raw] { raw->run(); });
  streams_ |= sink.streams();
  lanes_.push_back(std::move(lane));
}

template <class Event>
void SinkSet::fan_out(SinkStream stream, const Event& event) {
  for (const auto& lane : lanes_) {
    if ((lane->sink.streams() & stream) != 0) lane->push(event);
  }
}

void SinkSet::publish(const v1::Prediction& p) { fan_out(kPredictions, p); }
void SinkSet::publish(const v1::FusedFrame& f) { fan_out(kLiveFrames, f); }
void SinkSet::publish(const v1::DeviceStatus& s) { fan_out(kDeviceStatus, s); }
void SinkSet::publish(const v1::SessionEvent& e) { fan_out(kSessionEvents, e); }
void SinkSet::publish_recorded(const fusion::FusedFrame& f) { fan_out(kRecordedFrames, f); }
void SinkSet::publish_raw(const v1::RawChunk& c) { fan_out(kRawChunks, c); }

void SinkSet::drain() {
  for (const auto& lane : lanes_) {
    if (!lane->options.queued) continue;
    std::unique_lock lock(lane->mu);
    lane->draining = true;
    lane->ready.notify_one();
    lane->idle.wait(lock, [&] { return lane->stopping || (lane->queue.empty() && !lane->busy); });
  }
}

void SinkSet::stop() {
  for (const auto& lane : lanes_) {
    {
      std::lock_guard lock(lane->mu);
      lane->stopping = true;
    }
    lane->ready.notify_all();
    if (lane->thread.joinable()) lane->thread.join();
  }
}

std::vector<v1::SinkStatus> SinkSet::status() const {
  std::vector<v1::SinkStatus> out;
  for (const auto& lane : lanes_) {
    std::lock_guard lock(lane->mu);
    v1::SinkStatus s;
    s.set_name(std::string(lane->sink.name()));
    s.set_queued(lane->options.queued);
    if (lane->options.queued) s.set_capacity(static_cast<std::uint32_t>(lane->options.capacity));
    s.set_waiting(static_cast<std::uint32_t>(lane->queue.size()));
    s.set_delivered(lane->delivered);
    s.set_dropped(lane->dropped);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace graspd::capture
