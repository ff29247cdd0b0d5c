// Building a move tree: validate the tags, sort them by (cf, clip, frame), find each band's range (or, for an
// empty band, the tags nearest it), build the KD indexes, and lay everything out as the tree file's bytes.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>
#include <unordered_set>

#include "matcher/tree_impl.hpp"

namespace graspd::matcher {

namespace {

std::string name_of(const Tag& t) { return "tag clip \"" + t.clip + "\" frame " + std::to_string(t.frame); }

bool finite(const core::Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

core::Status check_params(const TreeParams& p) {
  for (const CfBand* b : {&p.bands.far, &p.bands.near, &p.bands.inside}) {
    if (std::isnan(b->lo) || std::isnan(b->hi) || b->lo > b->hi) return core::make_error("tree parameters: a cf band has lo > hi");
  }
  for (double w : {p.weights.velocity, p.weights.pole, p.weights.forearm}) {
    if (!(w >= 0.0) || !std::isfinite(w)) return core::make_error("tree parameters: weights must be finite and >= 0");
  }
  if (p.block_size == 0) return core::make_error("tree parameters: block_size must be > 0");
  if (p.leaf_max_size == 0) return core::make_error("tree parameters: leaf_max_size must be > 0");
  if (!(p.default_threshold >= 0.0)) return core::make_error("tree parameters: default_threshold must be >= 0");
  if (auto st = check_blend(p.blend); !st) return core::make_error("tree parameters: " + st.error().message);
  return core::ok_status();
}

core::Status check_tag(const Tag& t, std::size_t hand_angles, bool* keypoints) {
  if (t.clip.empty()) return core::make_error(name_of(t) + ": empty clip id");
  if (!finite(t.arm.velocity) || !finite(t.arm.pole) || !finite(t.arm.forearm)) {
    return core::make_error(name_of(t) + ": arm components are not finite");
  }
  if (!std::isfinite(t.cf)) return core::make_error(name_of(t) + ": cf is not finite");
  if (t.hand.angles_rad.size() != hand_angles) {
    return core::make_error(name_of(t) + ": " + std::to_string(t.hand.angles_rad.size()) + " hand angles, the first tag has " +
                            std::to_string(hand_angles));
  }
  for (double a : t.hand.angles_rad) {
    if (!std::isfinite(a)) return core::make_error(name_of(t) + ": a hand angle is not finite");
  }
  if (t.hand.keypoints_m) {
    *keypoints = true;
    for (const core::Vec3& k : *t.hand.keypoints_m) {
      if (!finite(k)) return core::make_error(name_of(t) + ": a keypoint is not finite");
    }
  }
  return core::ok_status();
}

void append(std::vector<double>& out, const core::Vec3& v) { out.insert(out.end(), {v.x, v.y, v.z}); }

// [first, last) of the sorted cf values whose band gap equals `gap`, searching [from, to) (gap is monotone there).
std::pair<std::uint32_t, std::uint32_t> gap_range(const std::vector<double>& cf, std::uint32_t from, std::uint32_t to,
                                                  const CfBand& band, bool below) {
  if (below) {
    const double g = band_gap(cf[to - 1], band);
    auto it = std::partition_point(cf.begin() + from, cf.begin() + to, [&](double c) { return band_gap(c, band) > g; });
    return {static_cast<std::uint32_t>(it - cf.begin()), to};
  }
  const double g = band_gap(cf[from], band);
  auto it = std::partition_point(cf.begin() + from, cf.begin() + to, [&](double c) { return band_gap(c, band) <= g; });
  return {from, static_cast<std::uint32_t>(it - cf.begin())};
}

struct Range {
  std::uint32_t begin, end;
  detail::PartKind kind;
};

std::vector<Range> band_ranges(const std::vector<double>& cf, const CfBand& band) {
  const auto n = static_cast<std::uint32_t>(cf.size());
  const auto a = static_cast<std::uint32_t>(std::lower_bound(cf.begin(), cf.end(), band.lo) - cf.begin());
  const auto b = static_cast<std::uint32_t>(std::upper_bound(cf.begin(), cf.end(), band.hi) - cf.begin());
  if (a < b) return {{a, b, detail::PartKind::band}};
  std::vector<Range> out;
  if (n == 0) return out;
  const double g_below = a > 0 ? band_gap(cf[a - 1], band) : std::numeric_limits<double>::infinity();
  const double g_above = b < n ? band_gap(cf[b], band) : std::numeric_limits<double>::infinity();
  if (a > 0 && g_below <= g_above) {
    auto [f, l] = gap_range(cf, 0, a, band, true);
    out.push_back({f, l, detail::PartKind::fallback});
  }
  if (b < n && g_above <= g_below) {
    auto [f, l] = gap_range(cf, b, n, band, false);
    out.push_back({f, l, detail::PartKind::fallback});
  }
  return out;
}

// Drops from `order` (cf, then clip, then frame) every tag whose feature and cf equal those of a tag before it.
// Such a tag can never be an answer: for every query the two have the same distance, the same C1 and C2
// membership and the same band gap, and the tie rule picks the one earlier in that order. Every answer is the one
// the full tag set gives, and a search does not visit each of a run of identical tags (an arm held still, its
// 12-bit counts unchanged: thousands of tags at distance 0 from a rest query, which the tie rule would compare).
// With context, tags that differ only in it are all kept (the blend method tells them apart).
void drop_shadowed(std::vector<std::uint32_t>& order, const std::vector<Tag>& tags, const FeatureWeights& weights) {
  using Key = std::array<std::uint64_t, kFeatureDims + 4>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (const std::uint64_t v : k) h = (h ^ v) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  auto bits = [](double v) {
    v += 0.0;  // -0.0 and 0.0 are one value here
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  std::unordered_set<Key, KeyHash> seen;
  seen.reserve(order.size());
  std::vector<std::uint32_t> kept;
  kept.reserve(order.size());
  for (const std::uint32_t i : order) {
    const ArmFeature f = arm_feature(tags[i].arm, weights);
    Key k{};
    for (int d = 0; d < kFeatureDims; ++d) k[static_cast<std::size_t>(d)] = bits(f[static_cast<std::size_t>(d)]);
    k[kFeatureDims] = bits(tags[i].cf);
    if (const auto& c = tags[i].context) {
      k[kFeatureDims + 1] = bits(c->distance_m);
      k[kFeatureDims + 2] = bits(c->approach_mps);
      k[kFeatureDims + 3] = bits(c->object_size_m);
    }
    if (seen.insert(k).second) kept.push_back(i);
  }
  order.swap(kept);
}

}  // namespace

core::Result<MoveTree> MoveTree::build(std::vector<Tag> tags, const TreeParams& params, const ProgressFn& progress) {
  if (auto st = check_params(params); !st) return st.error();
  if (tags.size() > 0xFFFFFFF0ull) return core::make_error("too many tags for one tree");
  const std::size_t n = tags.size();
  const std::size_t hand_angles = n ? tags[0].hand.angles_rad.size() : 0;
  bool keypoints = false;
  for (const Tag& t : tags) {
    if (auto st = check_tag(t, hand_angles, &keypoints); !st) return st.error();
  }
  detail::TreeContent c;
  c.params = params;
  c.hand_angles = static_cast<std::uint32_t>(hand_angles);
  for (const Tag& t : tags) c.clip_names.push_back(t.clip);
  std::sort(c.clip_names.begin(), c.clip_names.end());
  c.clip_names.erase(std::unique(c.clip_names.begin(), c.clip_names.end()), c.clip_names.end());
  const bool context = n > 0 && std::all_of(tags.begin(), tags.end(), [](const Tag& t) { return t.context.has_value(); });
  for (const Tag& t : tags) {
    if (t.context && !(std::isfinite(t.context->distance_m) && std::isfinite(t.context->approach_mps) &&
                       std::isfinite(t.context->object_size_m))) {
      return core::make_error(name_of(t) + ": context is not finite");
    }
  }
  if (params.method == MatchMethod::blend && !context) {
    return core::make_error("tree parameters: method blend needs every tag's context (distance, approach, object "
                            "size); tags from --tags without \"context\" have none: use --method paper");
  }
  std::vector<std::uint32_t> rank(n);
  for (std::size_t i = 0; i < n; ++i) {
    rank[i] = static_cast<std::uint32_t>(std::lower_bound(c.clip_names.begin(), c.clip_names.end(), tags[i].clip) -
                                         c.clip_names.begin());
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto by_id = [&](std::uint32_t a, std::uint32_t b) {
    return rank[a] != rank[b] ? rank[a] < rank[b] : tags[a].frame < tags[b].frame;
  };
  std::sort(order.begin(), order.end(), by_id);
  for (std::size_t i = 1; i < n; ++i) {
    if (!by_id(order[i - 1], order[i])) {
      return core::make_error(name_of(tags[order[i]]) +
                              ": duplicate tag (two tags of this clip name and frame: a clip name must name one clip)");
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return tags[a].cf < tags[b].cf; });
  drop_shadowed(order, tags, params.weights);
  const std::size_t kept = order.size();

  for (const std::uint32_t i : order) {
    const Tag& t = tags[i];
    const ArmFeature f = arm_feature(t.arm, params.weights);
    c.features.insert(c.features.end(), f.begin(), f.end());
    append(c.arm, t.arm.velocity);
    append(c.arm, t.arm.pole);
    append(c.arm, t.arm.forearm);
    c.cf.push_back(t.cf);
    c.clip_rank.push_back(rank[i]);
    c.frame.push_back(t.frame);
    c.hand.insert(c.hand.end(), t.hand.angles_rad.begin(), t.hand.angles_rad.end());
    c.has_keypoints.push_back(t.hand.keypoints_m ? 1 : 0);
    if (context) c.context.insert(c.context.end(), {t.context->distance_m, t.context->approach_mps, t.context->object_size_m});
    if (keypoints) {
      for (int k = 0; k < kKeypoints; ++k) append(c.keypoints, t.hand.keypoints_m ? (*t.hand.keypoints_m)[k] : core::Vec3{});
    }
  }
  tags.clear();
  tags.shrink_to_fit();
  c.clip_order.resize(kept);
  std::iota(c.clip_order.begin(), c.clip_order.end(), 0u);
  std::sort(c.clip_order.begin(), c.clip_order.end(), [&c](std::uint32_t a, std::uint32_t b) {
    return c.clip_rank[a] != c.clip_rank[b] ? c.clip_rank[a] < c.clip_rank[b] : c.frame[a] < c.frame[b];
  });

  std::vector<std::pair<std::uint32_t, Range>> plan;
  if (kept > 0) plan.push_back({0, {0, static_cast<std::uint32_t>(kept), detail::PartKind::all}});
  for (int z = 0; z < kZoneCount; ++z) {
    for (const Range& r : band_ranges(c.cf, params.bands.of(static_cast<Zone>(z)))) plan.push_back({z + 1u, r});
  }
  for (std::size_t at = 0; at < kept; at += params.block_size) {
    const auto end = static_cast<std::uint32_t>(std::min<std::size_t>(kept, at + params.block_size));
    plan.push_back({detail::kBlockRole, {static_cast<std::uint32_t>(at), end, detail::PartKind::block}});
  }
  std::size_t total = 0, done = 0;
  for (const auto& [role, r] : plan) total += r.end - r.begin;
  for (const auto& [role, r] : plan) {
    c.parts.push_back({role, r.kind, detail::KdIndex::build(c.features.data(), r.begin, r.end, params.leaf_max_size)});
    done += r.end - r.begin;
    if (progress) progress(done, total);
  }
  return from_bytes(detail::serialize_tree(c), "<built tree>", Verify::structure);
}

TreeStats MoveTree::stats() const {
  const Impl& m = *impl_;
  TreeStats s;
  s.tags = m.n;
  s.clips = m.clips;
  s.hand_angles = m.hand_angles;
  s.keypoints = m.keypoints;
  s.file_bytes = m.bytes.size();
  for (const detail::IndexPart& p : m.parts) {
    TreeStats::Part part;
    if (p.role == detail::kBlockRole) {
      s.index_bytes += p.index.memory_bytes();
      ++s.blocks;
      continue;
    }
    part.role = p.role == 0 ? "all" : std::string(zone_name(static_cast<Zone>(p.role - 1)));
    part.kind = p.kind == detail::PartKind::all ? "all" : (p.kind == detail::PartKind::band ? "band" : "fallback");
    part.begin = p.index.begin();
    part.end = p.index.end();
    part.nodes = p.index.node_count();
    if (part.end > part.begin) {
      part.cf_min = m.cf[part.begin];
      part.cf_max = m.cf[part.end - 1];
    }
    s.index_bytes += p.index.memory_bytes();
    s.parts.push_back(part);
  }
  if (m.n > 0) {
    s.cf_min = m.cf.front();
    s.cf_max = m.cf.back();
    s.feature_min.fill(std::numeric_limits<double>::infinity());
    s.feature_max.fill(-std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < m.n; ++i) {
      for (int d = 0; d < kFeatureDims; ++d) {
        s.feature_min[d] = std::min(s.feature_min[d], m.features[i * kFeatureDims + d]);
        s.feature_max[d] = std::max(s.feature_max[d], m.features[i * kFeatureDims + d]);
      }
    }
  }
  return s;
}

}  // namespace graspd::matcher
