// ProbedOpener: lets whoever runs the exoskeleton open its transport before the driver's turn, so that an absent
// device is retried and logged by the device manager rather than by the driver at every attempt.
#pragma once

#include <functional>
#include <memory>

#include "core/result.hpp"

namespace graspd::drivers::gypsy {

// An opener tried by the device before the driver's turn: probe() opens the transport and keeps it until
// the driver's opener (for_driver) takes it; the driver's opener opens anew only if nothing is kept.
template <class T>
class ProbedOpener {
 public:
  using Opener = std::function<core::Result<std::unique_ptr<T>>()>;
  explicit ProbedOpener(Opener open) : open_(std::move(open)) {}
  core::Status probe() {
    if (ready_) return core::ok_status();
    auto t = open_();
    if (!t) return t.error();
    ready_ = std::move(*t);
    return core::ok_status();
  }
  bool ready() const { return ready_ != nullptr; }
  Opener for_driver() {
    return [this]() -> core::Result<std::unique_ptr<T>> {
      if (ready_) return std::move(ready_);
      return open_();
    };
  }

 private:
  Opener open_;
  std::unique_ptr<T> ready_;
};

}  // namespace graspd::drivers::gypsy
