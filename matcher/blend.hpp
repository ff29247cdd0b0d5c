// Temporal blending of handshapes: a critically damped spring per value toward the chosen tag's handshape,
// solved exactly for any time step (stable, no overshoot from rest, bounded change per step: no popping).
#pragma once

#include <cstddef>
#include <vector>

#include "core/time.hpp"

namespace graspd::matcher {

// ω·T for which a step is 95% covered after the blend time T: (1 + a)·e^(−a) = 0.05.
inline constexpr double kBlend95 = 4.743864518;

class CriticalBlend {
 public:
  explicit CriticalBlend(core::Nanos blend_time_ns = 150'000'000);
  // Starts at `values` at rest.
  void snap(const std::vector<double>& values);
  // Moves toward `target` over dt_ns (dt ≤ 0 leaves the state as it is). Sizes must match snap()'s.
  void step(const std::vector<double>& target, core::Nanos dt_ns);
  const std::vector<double>& values() const { return x_; }
  const std::vector<double>& rates() const { return v_; }  // per second
  bool empty() const { return x_.empty(); }
  double omega() const { return omega_; }

 private:
  double omega_;
  std::vector<double> x_, v_;
};

}  // namespace graspd::matcher
