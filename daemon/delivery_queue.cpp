// DeliveryQueue: the per-subscriber policies and the drop accounting that dropped_before reports.
#include "daemon/delivery_queue.hpp"

#include <algorithm>

#include "protocol/framing.hpp"

namespace graspd::daemon {

namespace v1 = graspd::v1;

Outgoing make_outgoing(std::shared_ptr<const v1::ServerMessage> message, bool event, std::size_t max_bytes) {
  Outgoing o;
  auto frame = protocol::encode_frame(*message, max_bytes);
  o.frame = std::make_shared<const std::string>(frame ? std::move(frame.value()) : std::string());
  o.message = std::move(message);
  o.event = event;
  return o;
}

bool set_dropped_before(v1::ServerMessage& m, std::uint64_t dropped) {
  switch (m.body_case()) {
    case v1::ServerMessage::kPrediction: m.mutable_prediction()->set_dropped_before(dropped); return true;
    case v1::ServerMessage::kFusedFrame: m.mutable_fused_frame()->set_dropped_before(dropped); return true;
    case v1::ServerMessage::kDeviceStatus: m.mutable_device_status()->set_dropped_before(dropped); return true;
    case v1::ServerMessage::kSessionEvent: m.mutable_session_event()->set_dropped_before(dropped); return true;
    default: return false;
  }
}

DeliveryQueue::DeliveryQueue(v1::DeliveryPolicy policy, std::size_t capacity, std::size_t max_bytes)
    : policy_(policy), capacity_(std::max<std::size_t>(capacity, 1)), max_bytes_(max_bytes) {
  if (policy_ == v1::LATEST_ONLY) capacity_ = 1;
}

void DeliveryQueue::reconfigure(v1::DeliveryPolicy policy, std::size_t capacity) {
  policy_ = policy;
  capacity_ = policy == v1::LATEST_ONLY ? 1 : std::max<std::size_t>(capacity, 1);
  while (events_ > capacity_) drop_oldest_event();
}

void DeliveryQueue::drop_oldest_event() {
  const auto it = std::find_if(items_.begin(), items_.end(), [](const Outgoing& o) { return o.event; });
  if (it == items_.end()) return;
  items_.erase(it);
  --events_;
  ++pending_drops_;
  ++dropped_total_;
}

DeliveryQueue::Push DeliveryQueue::push_event(Outgoing item) {
  item.event = true;
  Push result = Push::queued;
  if (events_ >= capacity_) {
    if (policy_ == v1::DISCONNECT_WHEN_SLOW) return Push::overflow;
    drop_oldest_event();
    result = Push::dropped;
  }
  items_.push_back(std::move(item));
  ++events_;
  return result;
}

void DeliveryQueue::push_control(Outgoing item) {
  item.event = false;
  items_.push_back(std::move(item));
}

void DeliveryQueue::clear_events() {
  std::erase_if(items_, [](const Outgoing& o) { return o.event; });
  events_ = 0;
}

Outgoing DeliveryQueue::pop() {
  Outgoing o = std::move(items_.front());
  items_.pop_front();
  if (!o.event) return o;
  --events_;
  if (pending_drops_ > 0 && o.message) {
    auto copy = std::make_shared<v1::ServerMessage>(*o.message);
    set_dropped_before(*copy, pending_drops_);
    o = make_outgoing(std::move(copy), true, max_bytes_);
    pending_drops_ = 0;
  }
  return o;
}

}  // namespace graspd::daemon
