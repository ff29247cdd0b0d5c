// Fingertip spread and its calibration from the take.
#include "importers/spread.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace graspd::importers {

double fingertip_spread(const std::array<core::Vec3, matcher::kKeypoints>& k) {
  core::Vec3 c;
  for (int i = 5; i < matcher::kKeypoints; ++i) c += k[i];
  c *= 1.0 / 3.0;
  double d = 0.0;
  for (int i = 0; i < 5; ++i) d += core::distance(k[i], c);
  return d / 5.0;
}

double percentile(std::span<const double> values, double p) {
  if (values.empty()) return 0.0;
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

core::Result<SpreadCalibration> estimate_spread(std::span<const double> spreads_m) {
  if (spreads_m.size() < 10) {
    return core::make_error("too few usable frames (" + std::to_string(spreads_m.size()) +
                            ") to estimate the flat and fist spreads; give hand.flat_spread_m and hand.fist_spread_m");
  }
  SpreadCalibration c{percentile(spreads_m, kFlatPercentile), percentile(spreads_m, kFistPercentile), true};
  if (!(c.flat_m - c.fist_m > 1e-4)) {
    return core::make_error(
        "the hand's fingertip spread hardly changes in this take (5th to 95th percentile within 0.1 mm); "
        "give hand.flat_spread_m and hand.fist_spread_m");
  }
  return c;
}

}  // namespace graspd::importers
