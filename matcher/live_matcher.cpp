// The live matcher: query, hysteresis, blending.
#include "matcher/live_matcher.hpp"

#include <cmath>

namespace graspd::matcher {

namespace {
std::vector<double> flatten(const std::array<core::Vec3, kKeypoints>& k) {
  std::vector<double> v;
  v.reserve(3 * kKeypoints);
  for (const core::Vec3& p : k) v.insert(v.end(), {p.x, p.y, p.z});
  return v;
}
std::array<core::Vec3, kKeypoints> unflatten(const std::vector<double>& v) {
  std::array<core::Vec3, kKeypoints> k;
  for (int i = 0; i < kKeypoints; ++i) k[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return k;
}
}  // namespace

LiveMatcher::LiveMatcher(std::shared_ptr<const MoveTree> tree, LiveParams params)
    : tree_(std::move(tree)), params_(params), version_(tree_->version_hex()), angles_(params.blend_time_ns),
      keypoints_(params.blend_time_ns) {}

void LiveMatcher::reset() {
  current_.reset();
  last_time_.reset();
  angles_.snap({});
  keypoints_.snap({});
  keypoints_live_ = false;
}

bool LiveMatcher::keep_current(const ArmFeature& f, const MatchAnswer& best, Zone zone, double tau, double* distance) const {
  if (!current_) return false;
  const std::uint32_t c = *current_;
  const double d = std::sqrt(feature_distance_sq(f.data(), tree_->feature(c)));
  const bool in_c1 = best.c1_all || d <= tau;
  const bool in_c2 = in_c1 && band_gap(tree_->cf(c), tree_->params().bands.of(zone)) == best.c2_gap;
  if (!in_c2 || best.distance + params_.switch_margin < d) return false;
  *distance = d;
  return true;
}

void LiveMatcher::blend_toward(const Handshape& target, core::Nanos time_ns, bool first) {
  const core::Nanos dt = last_time_ ? time_ns - *last_time_ : 0;
  if (first || angles_.empty()) {
    angles_.snap(target.angles_rad);
  } else {
    angles_.step(target.angles_rad, dt);
  }
  if (target.keypoints_m) {
    const std::vector<double> k = flatten(*target.keypoints_m);
    if (!keypoints_live_ || first) {
      keypoints_.snap(k);
    } else {
      keypoints_.step(k, dt);
    }
    keypoints_live_ = true;
  } else {
    keypoints_live_ = false;
  }
  if (!last_time_ || time_ns > *last_time_) last_time_ = time_ns;
}

Prediction LiveMatcher::update(const LiveInput& in) {
  Prediction p;
  p.tree_version = version_;
  p.time_ns = in.time_ns;
  const ArmFeature f = tree_->feature_of(in.arm);
  const Zone zone = classify_zone(in.effector_m, in.object, tree_->params().zones);
  const double tau = params_.threshold < 0.0 ? tree_->params().default_threshold : params_.threshold;
  const MatchAnswer best = tree_->match(f, zone, tau);
  p.zone = zone;
  if (!best.found) return p;
  double distance = best.distance;
  const bool first = !current_;
  if (!keep_current(f, best, zone, tau, &distance)) {
    p.switched = current_.has_value() && *current_ != best.tag;
    current_ = best.tag;
    distance = best.distance;
  }
  const std::uint32_t c = *current_;
  p.valid = true;
  p.tag = c;
  p.clip = std::string(tree_->clip(c));
  p.frame = tree_->frame(c);
  if (hand_of_ != c) {
    auto hand = tree_->hand(c);
    if (!hand) {
      p.valid = false;
      p.error = hand.error().message;
      return p;
    }
    hand_ = std::move(*hand);
    hand_of_ = c;
  }
  p.handshape = hand_;
  p.distance = distance;
  p.fallback = best.fallback;
  blend_toward(p.handshape, in.time_ns, first);
  p.blended.angles_rad = angles_.values();
  if (keypoints_live_) p.blended.keypoints_m = unflatten(keypoints_.values());
  return p;
}

}  // namespace graspd::matcher
