// The evaluation's baselines: a tree without layer 2, and the distance-only hand.
#include "matcher/baseline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace graspd::matcher {

TreeParams nearest_neighbour_params(TreeParams params) {
  const double inf = std::numeric_limits<double>::infinity();
  params.bands.far = {-inf, inf};
  params.bands.near = {-inf, inf};
  params.bands.inside = {-inf, inf};
  return params;
}

double box_distance(const core::Vec3& p, const ObjectBox& box) {
  auto axis = [](double v, double c, double size) { return std::max(0.0, std::abs(v - c) - size / 2); };
  const core::Vec3 d{axis(p.x, box.center_m.x, box.size_m.x), axis(p.y, box.center_m.y, box.size_m.y),
                     axis(p.z, box.center_m.z, box.size_m.z)};
  return core::norm(d);
}

namespace {

// Mean handshape and mean distance of tags order[begin, end).
void mean_of(std::span<const Tag> tags, std::span<const double> distance_m, const std::vector<std::size_t>& order,
             std::size_t begin, std::size_t end, std::vector<double>& hand, double& distance) {
  hand.assign(tags[order[begin]].hand.angles_rad.size(), 0.0);
  distance = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    const Tag& t = tags[order[k]];
    for (std::size_t j = 0; j < hand.size(); ++j) hand[j] += t.hand.angles_rad[j];
    distance += distance_m[order[k]];
  }
  const double n = static_cast<double>(end - begin);
  for (double& v : hand) v /= n;
  distance /= n;
}

}  // namespace

core::Result<DistanceHand> DistanceHand::fit(std::span<const Tag> tags, std::span<const double> distance_m,
                                             double fraction) {
  if (tags.empty()) return core::make_error("distance baseline: no training tags");
  if (tags.size() != distance_m.size()) {
    return core::make_error("distance baseline: " + std::to_string(tags.size()) + " tags but " +
                            std::to_string(distance_m.size()) + " distances");
  }
  if (!(fraction > 0.0 && fraction <= 0.5)) return core::make_error("distance baseline: fraction must be in (0, 0.5]");
  const std::size_t hand_size = tags.front().hand.angles_rad.size();
  for (const Tag& t : tags) {
    if (t.hand.angles_rad.size() != hand_size) {
      return core::make_error("distance baseline: tag " + t.clip + " frame " + std::to_string(t.frame) + " has " +
                              std::to_string(t.hand.angles_rad.size()) + " hand angles, the first tag " +
                              std::to_string(hand_size));
    }
  }
  std::vector<std::size_t> order(tags.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (tags[a].cf != tags[b].cf) return tags[a].cf < tags[b].cf;
    if (tags[a].clip != tags[b].clip) return tags[a].clip < tags[b].clip;
    return tags[a].frame < tags[b].frame;
  });
  const std::size_t k = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(tags.size()) - 1e-9)));
  DistanceHand h;
  mean_of(tags, distance_m, order, 0, k, h.closed_, h.d_closed_);
  mean_of(tags, distance_m, order, order.size() - k, order.size(), h.open_, h.d_open_);
  h.cf_closed_ = h.cf_open_ = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    h.cf_closed_ += tags[order[i]].cf / static_cast<double>(k);
    h.cf_open_ += tags[order[order.size() - 1 - i]].cf / static_cast<double>(k);
  }
  return h;
}

double DistanceHand::openness(double distance_m) const {
  const double span = d_open_ - d_closed_;
  if (!(span > 1e-9)) return distance_m > d_closed_ ? 1.0 : 0.0;  // degenerate: a step at d_closed
  return std::clamp((distance_m - d_closed_) / span, 0.0, 1.0);
}

double DistanceHand::cf_at(double distance_m) const {
  return cf_closed_ + openness(distance_m) * (cf_open_ - cf_closed_);
}

std::vector<double> DistanceHand::at(double distance_m) const {
  const double s = openness(distance_m);
  std::vector<double> hand(closed_.size());
  for (std::size_t j = 0; j < hand.size(); ++j) hand[j] = closed_[j] + s * (open_[j] - closed_[j]);
  return hand;
}

}  // namespace graspd::matcher
