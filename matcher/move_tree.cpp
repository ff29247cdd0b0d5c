// Building the move tree from tags, its accessors, and the paper query (docs/tags-and-queries.md) on the per-band
// KD-trees.
#include "matcher/move_tree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "matcher/tree_impl.hpp"

namespace graspd::matcher {

MoveTree::MoveTree() : impl_(std::make_unique<Impl>()) {}
MoveTree::~MoveTree() = default;
MoveTree::MoveTree(MoveTree&&) noexcept = default;
MoveTree& MoveTree::operator=(MoveTree&&) noexcept = default;

std::size_t MoveTree::size() const { return impl_->n; }
const TreeParams& MoveTree::params() const { return impl_->params; }
std::uint64_t MoveTree::version() const { return impl_->version; }
std::string MoveTree::version_hex() const {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(impl_->version));
  return buf;
}
std::size_t MoveTree::clip_count() const { return impl_->clips; }
std::size_t MoveTree::hand_angles() const { return impl_->hand_angles; }
std::uint32_t MoveTree::clip_rank(std::uint32_t i) const { return impl_->clip_rank[i]; }
std::string_view MoveTree::clip(std::uint32_t i) const {
  const std::uint32_t r = impl_->clip_rank[i];
  const std::uint32_t from = impl_->clip_offsets[r];
  return {impl_->clip_chars.data() + from, impl_->clip_offsets[r + 1] - from};
}
std::int64_t MoveTree::frame(std::uint32_t i) const { return impl_->frame[i]; }
double MoveTree::cf(std::uint32_t i) const { return impl_->cf[i]; }
const double* MoveTree::feature(std::uint32_t i) const { return impl_->features.data() + std::size_t{i} * kFeatureDims; }

core::Result<ArmComponents> MoveTree::arm(std::uint32_t i) const {
  double a[kFeatureDims];
  if (auto st = impl_->read_rows(impl_->arm, std::size_t{i} * kFeatureDims, kFeatureDims, a, "arm components", i); !st) {
    return st.error();
  }
  return ArmComponents{{a[0], a[1], a[2]}, {a[3], a[4], a[5]}, {a[6], a[7], a[8]}};
}

core::Result<Handshape> MoveTree::hand(std::uint32_t i) const {
  Handshape h;
  h.angles_rad.resize(impl_->hand_angles);
  const std::size_t n = impl_->hand_angles;
  if (auto st = impl_->read_rows(impl_->hand, std::size_t{i} * n, n, h.angles_rad.data(), "hand", i); !st) {
    return st.error();
  }
  if (impl_->keypoints && impl_->has_kp[i]) {
    constexpr std::size_t kValues = kKeypoints * 3;
    double k[kValues];
    if (auto st = impl_->read_rows(impl_->kp, std::size_t{i} * kValues, kValues, k, "keypoints", i); !st) {
      return st.error();
    }
    std::array<core::Vec3, kKeypoints> pts;
    for (int j = 0; j < kKeypoints; ++j) pts[j] = {k[3 * j], k[3 * j + 1], k[3 * j + 2]};
    h.keypoints_m = pts;
  }
  return h;
}

core::Result<Tag> MoveTree::tag(std::uint32_t i) const {
  auto a = arm(i);
  if (!a) return a.error();
  auto h = hand(i);
  if (!h) return h.error();
  Tag t{std::string(clip(i)), frame(i), *a, cf(i), std::move(*h), std::nullopt};
  if (has_context()) t.context = context(i);
  return t;
}

std::uint32_t MoveTree::format_version() const {
  return impl_->format_version ? impl_->format_version : detail::kFormatVersion;
}

bool MoveTree::has_context() const { return impl_->n > 0 && impl_->context.size() == impl_->n * detail::kContextValues; }

TagContext MoveTree::context(std::uint32_t i) const {
  const double* c = impl_->context.data() + std::size_t{i} * detail::kContextValues;
  return {c[0], c[1], c[2]};
}

void MoveTree::nearest_k(const ArmFeature& f, std::size_t k, std::vector<Neighbour>& out, float eps) const {
  out.clear();
  const Impl& m = *impl_;
  if (m.n == 0 || k == 0 || !m.all) return;
  thread_local detail::CandidateSet cs;
  cs.reset_k(k);
  m.all->search(f.data(), cs, eps);
  for (const detail::Candidate& c : cs.items()) out.push_back({c.index, std::sqrt(c.distance_sq)});
  std::sort(out.begin(), out.end(),
            [this](const Neighbour& a, const Neighbour& b) { return better(a.distance, a.index, b.distance, b.index); });
}

std::optional<std::uint32_t> MoveTree::next_in_clip(std::uint32_t i) const {
  const Impl& m = *impl_;
  if (m.clip_position.empty()) return std::nullopt;
  const std::size_t p = std::size_t{m.clip_position[i]} + 1;
  if (p >= m.n) return std::nullopt;
  const std::uint32_t next = m.clip_order[p];
  if (m.clip_rank[next] != m.clip_rank[i]) return std::nullopt;
  return next;
}

std::string_view match_method_name(MatchMethod m) { return m == MatchMethod::blend ? "blend" : "paper"; }

std::optional<MatchMethod> match_method_from_name(std::string_view name) {
  if (name == "paper") return MatchMethod::paper;
  if (name == "blend") return MatchMethod::blend;
  return std::nullopt;
}

core::Status check_blend(const BlendParams& b) {
  if (b.arm_candidates < 1 || b.arm_candidates > 4096) return core::make_error("blend: arm_candidates must be 1..4096");
  if (b.neighbours < 1 || b.neighbours > b.arm_candidates) {
    return core::make_error("blend: neighbours must be 1..arm_candidates (" + std::to_string(b.arm_candidates) + ")");
  }
  const std::pair<const char*, double> positive[] = {{"distance_scale_m", b.distance_scale_m},
                                                     {"approach_scale_mps", b.approach_scale_mps},
                                                     {"size_scale_m", b.size_scale_m},
                                                     {"distance_cap_m", b.distance_cap_m},
                                                     {"softening", b.softening}};
  for (const auto& [name, v] : positive) {
    if (!(v > 0.0) || !std::isfinite(v)) return core::make_error(std::string("blend: ") + name + " must be a finite number > 0");
  }
  if (!(b.follow_margin >= 0.0) || !std::isfinite(b.follow_margin)) {
    return core::make_error("blend: follow_margin must be a finite number >= 0");
  }
  if (!(b.search_eps >= 0.0) || !(b.search_eps <= 100.0)) return core::make_error("blend: search_eps must be 0..100");
  return core::ok_status();
}

bool MoveTree::better(double da, std::uint32_t a, double db, std::uint32_t b) const {
  if (da != db) return da < db;
  const std::uint32_t ra = impl_->clip_rank[a], rb = impl_->clip_rank[b];
  if (ra != rb) return ra < rb;
  return impl_->frame[a] < impl_->frame[b];
}

// ---------------------------------------------------------------------------------------------- query

namespace {

using Best = MoveTree::NearBand;

double resolve_threshold(double t, const TreeParams& p) { return t < 0.0 || std::isnan(t) ? p.default_threshold : t; }

}  // namespace

MatchAnswer MoveTree::match(const MatchQuery& q, double threshold) const {
  return match(feature_of(q.arm), zone_of(q), resolve_threshold(threshold, params()));
}

// Walks the cf-ordered blocks outward from the band (both sides, smallest possible gap first) and keeps the
// tags within τ at the smallest gap; stops once no unvisited block can reach that gap.
MoveTree::NearBand MoveTree::nearest_to_band(const ArmFeature& f, double tau, Zone zone, double* gap_out) const {
  const Impl& m = *impl_;
  const detail::BandView& band = m.bands[static_cast<int>(zone)];
  const CfBand& cf_band = m.params.bands.of(zone);
  const auto nblocks = static_cast<std::int64_t>(m.blocks.size());
  const std::int64_t bs = m.params.block_size;
  std::int64_t below = band.begin > 0 ? (static_cast<std::int64_t>(band.begin) - 1) / bs : -1;
  std::int64_t above = band.end < m.n ? static_cast<std::int64_t>(band.end) / bs : nblocks;
  const std::int64_t shared = below == above ? below : -1;
  bool shared_done = false;
  auto lb_below = [&](std::int64_t k) {
    return band_gap(m.cf[std::min<std::size_t>(m.blocks[k]->end(), band.begin) - 1], cf_band);
  };
  auto lb_above = [&](std::int64_t k) {
    return band_gap(m.cf[std::max<std::size_t>(m.blocks[k]->begin(), band.end)], cf_band);
  };
  thread_local detail::CandidateSet cs;
  thread_local std::vector<detail::Candidate> keep;
  keep.clear();
  double best_gap = std::numeric_limits<double>::infinity();
  const double inf = std::numeric_limits<double>::infinity();
  while (below >= 0 || above < nblocks) {
    const double gb = below >= 0 ? lb_below(below) : inf;
    const double ga = above < nblocks ? lb_above(above) : inf;
    if (std::min(gb, ga) > best_gap) break;
    const std::int64_t k = (below >= 0 && gb <= ga) ? below-- : above++;
    if (k == shared) {
      if (shared_done) continue;
      shared_done = true;
    }
    cs.reset(tau * tau, false);
    m.blocks[k]->search(f.data(), cs);
    for (const detail::Candidate& c : cs.items()) {
      if (!(std::sqrt(c.distance_sq) <= tau)) continue;
      const double g = band_gap(m.cf[c.index], cf_band);
      if (g < best_gap) {
        best_gap = g;
        keep.clear();
      }
      if (g == best_gap) keep.push_back(c);
    }
  }
  NearBand b;
  for (const detail::Candidate& c : keep) {
    const double d = std::sqrt(c.distance_sq);
    if (!b.found || better(d, c.index, b.distance, b.index)) b = {true, c.index, d};
  }
  *gap_out = b.found ? best_gap : 0.0;
  return b;
}

MatchAnswer MoveTree::match(const ArmFeature& f, Zone zone, double tau) const {
  const Impl& m = *impl_;
  MatchAnswer ans;
  ans.zone = zone;
  if (m.n == 0) return ans;
  tau = resolve_threshold(tau, m.params);
  const detail::BandView& band = m.bands[static_cast<int>(zone)];
  const CfBand& cf_band = m.params.bands.of(zone);
  thread_local detail::CandidateSet cs;
  const double tau_sq = tau * tau;

  // Best candidate by (distance, clip, frame), optionally only those within τ, with band gap == gap if given.
  auto pick = [&](bool within_tau, const double* gap) {
    Best b;
    for (const detail::Candidate& c : cs.items()) {
      const double d = std::sqrt(c.distance_sq);
      if (within_tau && !(d <= tau)) continue;
      if (gap && band_gap(m.cf[c.index], cf_band) != *gap) continue;
      if (!b.found || better(d, c.index, b.distance, b.index)) b = {true, c.index, d};
    }
    return b;
  };
  auto finish = [&](const Best& b, bool fallback, bool c1_all, double gap) {
    ans.found = b.found;
    ans.tag = b.index;
    ans.distance = b.distance;
    ans.fallback = fallback;
    ans.c1_all = c1_all;
    ans.c2_gap = gap;
    return ans;
  };

  if (band.in_band) {  // main path: the nearest in-band tag within τ
    cs.reset(tau_sq, true);
    for (const detail::KdIndex* p : band.parts) p->search(f.data(), cs);
    if (const Best b = pick(true, nullptr); b.found) return finish(b, false, false, 0.0);
  }
  // C2 fell back (or the band is empty). If any tag is within τ, C2 = the tags of C1 nearest the band in cf.
  cs.reset(tau_sq, true);
  m.all->search(f.data(), cs);
  if (pick(true, nullptr).found) {
    double gap = 0.0;
    const Best b = nearest_to_band(f, tau, zone, &gap);
    return finish(b, gap != 0.0, false, gap);
  }
  // C1 fell back to all tags: C2 is the band, or when that is empty the tags nearest it (precomputed parts).
  cs.reset(std::numeric_limits<double>::infinity(), true);
  for (const detail::KdIndex* p : band.parts) p->search(f.data(), cs);
  return finish(pick(false, nullptr), true, true, band.in_band ? 0.0 : band.gap);
}

}  // namespace graspd::matcher
