// A subscriber's outgoing queue with its delivery policy: latest only, bounded drop-oldest, or disconnect when
// slow. Pure (no sockets): the server pushes events and control frames, the writer pops them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "graspd/v1/graspd.pb.h"

namespace graspd::daemon {

// One frame to send. Events share one serialised frame between all subscribers; `message` is kept so a frame
// can be re-made with dropped_before set for a client that lost some.
struct Outgoing {
  std::shared_ptr<const graspd::v1::ServerMessage> message;
  std::shared_ptr<const std::string> frame;  // varint-delimited bytes of message
  bool event = false;                        // droppable by the policy; replies, Hello and errors never are
};

// Makes an Outgoing from a message (serialising it). Returns an empty frame if it is over max_bytes.
Outgoing make_outgoing(std::shared_ptr<const graspd::v1::ServerMessage> message, bool event, std::size_t max_bytes);

// Sets dropped_before on whichever event the envelope holds (prediction, fused frame, device status, session
// event). Returns false when the envelope holds no event.
bool set_dropped_before(graspd::v1::ServerMessage& message, std::uint64_t dropped);

class DeliveryQueue {
 public:
  enum class Push { queued, dropped, overflow };

  DeliveryQueue(graspd::v1::DeliveryPolicy policy, std::size_t capacity, std::size_t max_bytes);

  // Events waiting are bounded by the policy. `overflow` (DISCONNECT_WHEN_SLOW only) means the event was not
  // queued and the client must be disconnected.
  Push push_event(Outgoing item);
  void push_control(Outgoing item);

  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  std::size_t events_waiting() const { return events_; }
  std::uint64_t dropped_total() const { return dropped_total_; }

  // The next frame to send. An event that follows drops carries their count in dropped_before.
  Outgoing pop();

  void clear_events();
  void reconfigure(graspd::v1::DeliveryPolicy policy, std::size_t capacity);
  graspd::v1::DeliveryPolicy policy() const { return policy_; }
  std::size_t capacity() const { return capacity_; }

 private:
  void drop_oldest_event();

  graspd::v1::DeliveryPolicy policy_;
  std::size_t capacity_;
  std::size_t max_bytes_;
  std::deque<Outgoing> items_;
  std::size_t events_ = 0;
  std::uint64_t pending_drops_ = 0;  // dropped since the last event popped
  std::uint64_t dropped_total_ = 0;
};

}  // namespace graspd::daemon
