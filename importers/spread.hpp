// The convergence factor of imported frames: d = mean fingertip-to-palm-centroid distance of the keypoints,
// cf = (d − d_fist)/(d_flat − d_fist). d_flat and d_fist come from the map, or, when it gives none, from the take
// itself: the 95th and 5th percentiles of d over its usable frames (a take that holds both an open and a closed
// hand reads about 0…1; one that never closes reads a narrow range stretched to 0…1, which the import says).
#pragma once

#include <array>
#include <span>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "matcher/tag.hpp"

namespace graspd::importers {

inline constexpr double kFlatPercentile = 0.95;
inline constexpr double kFistPercentile = 0.05;
// An estimated flat − fist range below this fraction of the flat spread is reported as too narrow to trust.
inline constexpr double kNarrowSpreadFraction = 0.1;

struct SpreadCalibration {
  double flat_m = 0.0;
  double fist_m = 0.0;
  bool estimated = false;  // from the take's percentiles, not given
};

double fingertip_spread(const std::array<core::Vec3, matcher::kKeypoints>& k);

// From the take's spreads; fails when they hold fewer than 10 values or the two percentiles are within 0.1 mm.
core::Result<SpreadCalibration> estimate_spread(std::span<const double> spreads_m);

// The linear interpolation percentile (p in [0, 1]) of the values; values need not be sorted.
double percentile(std::span<const double> values, double p);

inline double convergence_factor(double spread_m, const SpreadCalibration& c) {
  return (spread_m - c.fist_m) / (c.flat_m - c.fist_m);
}

}  // namespace graspd::importers
