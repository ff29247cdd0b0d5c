// Critically damped blending, exact solution of x'' = ω²(g − x) − 2ωx'.
#include "matcher/blend.hpp"

#include <algorithm>
#include <cmath>

namespace graspd::matcher {

CriticalBlend::CriticalBlend(core::Nanos blend_time_ns)
    : omega_(kBlend95 / (static_cast<double>(std::max<core::Nanos>(blend_time_ns, 1)) * 1e-9)) {}

void CriticalBlend::snap(const std::vector<double>& values) {
  x_ = values;
  v_.assign(values.size(), 0.0);
}

void CriticalBlend::step(const std::vector<double>& target, core::Nanos dt_ns) {
  if (target.size() != x_.size()) {
    snap(target);
    return;
  }
  if (dt_ns <= 0) return;
  const double t = static_cast<double>(dt_ns) * 1e-9;
  const double decay = std::exp(-omega_ * t);
  for (std::size_t i = 0; i < x_.size(); ++i) {
    const double e0 = x_[i] - target[i];
    const double c = v_[i] + omega_ * e0;
    x_[i] = target[i] + (e0 + c * t) * decay;
    v_[i] = (v_[i] - omega_ * c * t) * decay;
  }
}

}  // namespace graspd::matcher
