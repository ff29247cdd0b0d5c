// The query by scanning every tag: the literal definition of docs/tags-and-queries.md, kept as the reference for
// the tests and benchmarks of the KD-tree path.
#include <cmath>
#include <limits>

#include "matcher/tree_impl.hpp"

namespace graspd::matcher {

namespace {

// One pass that tracks both readings of C1 (tags within τ; all tags) and, for each, the smallest band gap and
// the best tag among those at that gap. less(da, i, db, j) is the (distance, clip, frame) order.
template <class Dist, class Cf, class Less>
MatchAnswer scan(std::size_t n, Dist dist, Cf cf, Less less, const CfBand& band, double tau, Zone zone) {
  struct Track {
    bool found = false;
    double gap = std::numeric_limits<double>::infinity();
    std::uint32_t index = 0;
    double d = 0.0;
    void offer(double g, std::uint32_t i, double di, const Less& lt) {
      if (!found || g < gap) {
        *this = {true, g, i, di};
      } else if (g == gap && lt(di, i, d, index)) {
        index = i;
        d = di;
      }
    }
  };
  Track within, all;
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::uint32_t>(k);
    const double d = dist(i);
    const double g = band_gap(cf(i), band);
    all.offer(g, i, d, less);
    if (d <= tau) within.offer(g, i, d, less);
  }
  MatchAnswer a;
  a.zone = zone;
  const Track& t = within.found ? within : all;
  a.found = t.found;
  a.tag = t.index;
  a.distance = t.d;
  a.c1_all = !within.found;
  a.c2_gap = t.gap;
  a.fallback = a.c1_all || t.gap != 0.0;
  if (!t.found) a.c2_gap = 0.0;
  return a;
}

}  // namespace

MatchAnswer MoveTree::match_brute_force(const ArmFeature& f, Zone zone, double tau) const {
  const Impl& m = *impl_;
  if (tau < 0.0 || std::isnan(tau)) tau = m.params.default_threshold;
  MatchAnswer a = scan(
      m.n, [&](std::uint32_t i) { return std::sqrt(feature_distance_sq(f.data(), feature(i))); },
      [&](std::uint32_t i) { return m.cf[i]; },
      [this](double da, std::uint32_t i, double db, std::uint32_t j) { return better(da, i, db, j); },
      m.params.bands.of(zone), tau, zone);
  if (m.n == 0) a.fallback = false;
  return a;
}

MatchAnswer brute_force_match(std::span<const Tag> tags, const MatchQuery& q, double tau, const TreeParams& params) {
  if (tau < 0.0 || std::isnan(tau)) tau = params.default_threshold;
  const ArmFeature f = arm_feature(q.arm, params.weights);
  const Zone zone = classify_zone(q.effector_m, q.object, params.zones);
  auto less = [&](double da, std::uint32_t i, double db, std::uint32_t j) {
    if (da != db) return da < db;
    if (tags[i].clip != tags[j].clip) return tags[i].clip < tags[j].clip;
    return tags[i].frame < tags[j].frame;
  };
  MatchAnswer a = scan(
      tags.size(), [&](std::uint32_t i) { return feature_distance(f, arm_feature(tags[i].arm, params.weights)); },
      [&](std::uint32_t i) { return tags[i].cf; }, less, params.bands.of(zone), tau, zone);
  if (tags.empty()) a.fallback = false;
  return a;
}

}  // namespace graspd::matcher
