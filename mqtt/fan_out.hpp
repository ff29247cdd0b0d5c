// An EventSink that hands every event to several: graspd's socket server first (the live path pays nothing
// more), then the MQTT publisher. Each must itself never block (capture/interfaces.hpp).
#pragma once

#include <vector>

#include "capture/interfaces.hpp"

namespace graspd::mqtt {

class FanOut final : public capture::EventSink {
 public:
  explicit FanOut(std::vector<capture::EventSink*> sinks) : sinks_(std::move(sinks)) {}
  void publish(const graspd::v1::Prediction& e) override { for (auto* s : sinks_) s->publish(e); }
  void publish(const graspd::v1::FusedFrame& e) override { for (auto* s : sinks_) s->publish(e); }
  void publish(const graspd::v1::DeviceStatus& e) override { for (auto* s : sinks_) s->publish(e); }
  void publish(const graspd::v1::SessionEvent& e) override { for (auto* s : sinks_) s->publish(e); }

 private:
  std::vector<capture::EventSink*> sinks_;
};

}  // namespace graspd::mqtt
