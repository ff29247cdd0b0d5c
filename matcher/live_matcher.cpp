// The live matcher: query, hysteresis, blending.
#include "matcher/live_matcher.hpp"

#include <algorithm>
#include <cmath>

#include "matcher/context.hpp"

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
      keypoints_(params.blend_time_ns) {
  method_ = params_.method.value_or(tree_->params().method);
  if (method_ == MatchMethod::blend && !tree_->has_context()) method_ = MatchMethod::paper;  // a tree without context
}

void LiveMatcher::reset() {
  current_.reset();
  last_time_.reset();
  angles_.snap({});
  keypoints_.snap({});
  keypoints_live_ = false;
  last_effector_.reset();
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

const std::vector<double>* LiveMatcher::cached_hand(std::uint32_t index, std::string* error) {
  for (auto it = hand_cache_.rbegin(); it != hand_cache_.rend(); ++it) {
    if (it->first == index) return &it->second;
  }
  auto hand = tree_->hand(index);
  if (!hand) {
    *error = hand.error().message;
    return nullptr;
  }
  if (hand_cache_.size() >= kHandCache) hand_cache_.erase(hand_cache_.begin());
  hand_cache_.emplace_back(index, std::move(hand->angles_rad));
  return &hand_cache_.back().second;
}

Prediction LiveMatcher::update_blend(const LiveInput& in, const ArmFeature& f, Prediction p) {
  const BlendParams& b = tree_->params().blend;
  p.method = MatchMethod::blend;
  // The query's context, as matcher/context.hpp takes a tag's: distance now, approach from the previous input.
  const core::Nanos dt = last_effector_ ? in.time_ns - last_effector_ns_ : 0;
  const TagContext q = dt > 0 ? context_between(in.effector_m, *last_effector_, -dt, in.object)
                              : context_between(in.effector_m, in.effector_m, 0, in.object);
  if (!last_effector_ || dt > 0) {
    last_effector_ = in.effector_m;
    last_effector_ns_ = in.time_ns;
  }
  tree_->nearest_k(f, b.arm_candidates, neighbours_, static_cast<float>(b.search_eps));
  if (neighbours_.empty()) return p;
  scored_.clear();
  const double qd = std::min(q.distance_m, b.distance_cap_m);
  auto score = [&](std::uint32_t index, double arm) {
    const TagContext c = tree_->context(index);
    const double dd = (std::min(c.distance_m, b.distance_cap_m) - qd) / b.distance_scale_m;
    const double da = (c.approach_mps - q.approach_mps) / b.approach_scale_mps;
    const double ds = (c.object_size_m - q.object_size_m) / b.size_scale_m;
    return Scored{index, arm, std::sqrt(arm * arm + dd * dd + da * da + ds * ds)};
  };
  for (const MoveTree::Neighbour& n : neighbours_) scored_.push_back(score(n.index, n.distance));
  const std::size_t k = std::min<std::size_t>(b.neighbours, scored_.size());
  auto by_score = [this](const Scored& x, const Scored& y) { return tree_->better(x.score, x.index, y.score, y.index); };
  std::partial_sort(scored_.begin(), scored_.begin() + static_cast<std::ptrdiff_t>(k), scored_.end(), by_score);
  scored_.resize(k);
  // The chosen tag (the clip and frame clients see), motion matching's way: the current tag or one of the next two
  // of its clip (the clip followed forward as the arm moves on) is kept while it scores within the follow margin of
  // C2's best; else C2's best. A kept tag outside C2 joins the blend, so the hand always contains the chosen tag.
  Scored chosen = scored_[0];
  if (current_) {
    std::optional<Scored> follow;
    // A clip plays forward: a tag held for kHoldUpdates updates may only be followed by its successors.
    std::optional<std::uint32_t> t = held_ < kHoldUpdates ? std::optional<std::uint32_t>(*current_)
                                                         : tree_->next_in_clip(*current_);
    for (int step = 0; step < 3 && t; ++step, t = tree_->next_in_clip(*t)) {
      const Scored s = score(*t, std::sqrt(feature_distance_sq(f.data(), tree_->feature(*t))));
      if (!follow || s.score < follow->score) follow = s;
    }
    if (follow && follow->score <= scored_[0].score + b.follow_margin) chosen = *follow;
  }
  if (std::none_of(scored_.begin(), scored_.end(), [&](const Scored& s) { return s.index == chosen.index; })) {
    scored_.push_back(chosen);
  }
  const bool first = !current_;
  p.switched = current_.has_value() && *current_ != chosen.index;
  held_ = current_ == chosen.index ? held_ + 1 : 0;
  current_ = chosen.index;
  std::vector<double> sum;
  double weights = 0.0, cf = 0.0;
  for (const Scored& sc : scored_) {
    const std::vector<double>* hand = cached_hand(sc.index, &p.error);
    if (!hand) {
      p.valid = false;
      return p;
    }
    const double w = 1.0 / (sc.score + b.softening);
    p.served_tags.emplace_back(sc.index, w);
    if (sum.empty()) sum.assign(hand->size(), 0.0);
    for (std::size_t j = 0; j < sum.size(); ++j) sum[j] += w * (*hand)[j];
    cf += w * tree_->cf(sc.index);
    weights += w;
  }
  for (double& v : sum) v /= weights;
  for (auto& [index, w] : p.served_tags) w /= weights;
  p.valid = true;
  p.tag = *current_;
  p.clip = std::string(tree_->clip(*current_));
  p.frame = tree_->frame(*current_);
  p.distance = chosen.arm;
  p.cf = cf / weights;
  p.blended_tags = static_cast<std::uint32_t>(scored_.size());
  p.handshape.angles_rad = std::move(sum);
  blend_toward(p.handshape, in.time_ns, first);
  p.blended.angles_rad = angles_.values();
  return p;
}

Prediction LiveMatcher::update(const LiveInput& in) {
  Prediction p;
  p.tree_version = version_;
  p.time_ns = in.time_ns;
  const ArmFeature f = tree_->feature_of(in.arm);
  if (method_ == MatchMethod::blend) {
    p.zone = classify_zone(in.effector_m, in.object, tree_->params().zones);
    return update_blend(in, f, std::move(p));
  }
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
  p.cf = tree_->cf(c);
  p.served_tags = {{c, 1.0}};
  p.distance = distance;
  p.fallback = best.fallback;
  blend_toward(p.handshape, in.time_ns, first);
  p.blended.angles_rad = angles_.values();
  if (keypoints_live_) p.blended.keypoints_m = unflatten(keypoints_.values());
  return p;
}

}  // namespace graspd::matcher
