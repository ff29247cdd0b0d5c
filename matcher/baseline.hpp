// The evaluation's two baselines (issue 5): (a) plain motion matching, the nearest tag on the 9-D arm feature
// with no convergence-factor pruning, and (b) a hand that interpolates between the training set's open and closed
// handshapes by the effector's distance to the object alone. Pure.
#pragma once

#include <span>
#include <vector>

#include "core/result.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/tag.hpp"
#include "matcher/zones.hpp"

namespace graspd::matcher {

// Baseline (a): the same tree parameters with layer 2 switched off (every zone's band is the whole cf line), so a
// tree built with them answers every query with the tag nearest on the arm feature (ties: clip id, then frame),
// whatever the threshold. Run through LiveMatcher it gets the same hysteresis and blending as the move tree.
TreeParams nearest_neighbour_params(TreeParams params);

// Euclidean distance from p to the box (0 on or inside it), metres.
double box_distance(const core::Vec3& p, const ObjectBox& box);

// Baseline (b). From the training tags: `closed` = the per-joint mean handshape of the ⌈fraction·n⌉ tags with the
// lowest cf, `open` = that of the ⌈fraction·n⌉ tags with the highest cf (order: cf, clip id, frame);
// d_closed, d_open = the mean effector-to-box distance of the same tags. Then for an effector at distance d:
//   hand(d) = closed + s·(open − closed),  s = clamp((d − d_closed)/(d_open − d_closed), 0, 1).
class DistanceHand {
 public:
  // `distance_m[i]` is tag i's effector-to-box distance. Errors: no tags, sizes that differ, fraction ∉ (0, 0.5].
  static core::Result<DistanceHand> fit(std::span<const Tag> tags, std::span<const double> distance_m,
                                        double fraction = 0.1);
  double openness(double distance_m) const;  // s above
  std::vector<double> at(double distance_m) const;
  double cf_at(double distance_m) const;  // the same interpolation of the two sets' mean cf

  const std::vector<double>& open() const { return open_; }
  const std::vector<double>& closed() const { return closed_; }
  double d_open_m() const { return d_open_; }
  double d_closed_m() const { return d_closed_; }

 private:
  std::vector<double> open_, closed_;
  double d_open_ = 0.0, d_closed_ = 0.0;
  double cf_open_ = 1.0, cf_closed_ = 0.0;
};

}  // namespace graspd::matcher
