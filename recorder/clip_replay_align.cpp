// Order-keeping alignment of stored and re-fused frames (see clip_replay_align.hpp).
//
// The least-cost alignment is found as its equivalent: every frame costs its unpaired cost, and each pair (i, j)
// saves unpaired(i) + unpaired(j) − pair_cost(i, j) (at least one period); the best alignment is the chain of pairs,
// increasing in both indices, with the largest total saving. Candidate pairs are the frames within
// kMaxPairPeriods periods of each other (a handful per stored frame); the chain is built stored frame by stored
// frame with a Fenwick tree over the re-fused index holding the best chain ending before it: O(n log n).
#include "recorder/clip_replay_align.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

namespace graspd::recorder {
namespace {

using core::Nanos;

// A guard for degenerate times (many frames at one instant): candidates beyond this many per stored frame are
// not considered. Real clips have 2·kMaxPairPeriods + 1.
constexpr std::size_t kMaxCandidatesPerRow = 64;

Nanos median_step(const std::vector<Nanos>& t) {
  std::vector<Nanos> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return 10 * core::kNsPerMs;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return std::max<Nanos>(d[d.size() / 2], 1);
}

struct Candidate {
  std::size_t i, j;
  Nanos total;        // saving of the best chain ending with this pair
  std::ptrdiff_t prev;  // the chain's previous pair, -1 for none
};

// Prefix maximum over re-fused indices of (total, candidate); 1-based inside.
class BestBefore {
 public:
  explicit BestBefore(std::size_t n) : tree_(n + 1, {0, -1}) {}
  // The best chain whose last re-fused index is below j.
  std::pair<Nanos, std::ptrdiff_t> below(std::size_t j) const {
    std::pair<Nanos, std::ptrdiff_t> best{0, -1};
    for (std::size_t k = j; k > 0; k -= k & (~k + 1)) {
      if (tree_[k].first > best.first) best = tree_[k];
    }
    return best;
  }
  void offer(std::size_t j, Nanos total, std::ptrdiff_t id) {
    for (std::size_t k = j + 1; k < tree_.size(); k += k & (~k + 1)) {
      if (total > tree_[k].first) tree_[k] = {total, id};
    }
  }

 private:
  std::vector<std::pair<Nanos, std::ptrdiff_t>> tree_;
};

struct Costs {
  Nanos period, edge, inside;
  std::size_t edge_frames;
  Nanos unpaired(std::size_t index, std::size_t size) const {
    return index >= edge_frames && index + edge_frames < size ? inside : edge;
  }
  Nanos pair(Nanos a, Nanos b) const { return std::min<Nanos>(std::llabs(a - b), period); }
};

}  // namespace

FrameAlignment align_frames(const std::vector<Nanos>& stored_ns, const std::vector<Nanos>& replayed_ns,
                            std::size_t edge_frames) {
  FrameAlignment out;
  out.period_ns = median_step(stored_ns.size() >= 2 ? stored_ns : replayed_ns);
  if (stored_ns.empty() || replayed_ns.empty()) return out;
  const Nanos p = out.period_ns;
  const Costs cost{p, p, 10 * p, edge_frames};
  const Nanos window = kMaxPairPeriods * p;
  const std::size_t n = stored_ns.size(), m = replayed_ns.size();

  std::vector<Candidate> cands;
  BestBefore best(m);
  std::size_t lo = 0;
  std::ptrdiff_t top = -1;
  for (std::size_t i = 0; i < n; ++i) {
    while (lo < m && replayed_ns[lo] < stored_ns[i] - window) ++lo;
    const std::size_t row = cands.size();
    for (std::size_t j = lo; j < m && replayed_ns[j] <= stored_ns[i] + window && j - lo < kMaxCandidatesPerRow; ++j) {
      const Nanos saving = cost.unpaired(i, n) + cost.unpaired(j, m) - cost.pair(stored_ns[i], replayed_ns[j]);
      const auto [before, prev] = best.below(j);
      cands.push_back({i, j, before + saving, prev});
    }
    for (std::size_t c = row; c < cands.size(); ++c) {  // offered after the row: a chain takes one pair per row
      best.offer(cands[c].j, cands[c].total, static_cast<std::ptrdiff_t>(c));
      if (top < 0 || cands[c].total > cands[static_cast<std::size_t>(top)].total) top = static_cast<std::ptrdiff_t>(c);
    }
  }
  for (std::ptrdiff_t c = top; c >= 0; c = cands[static_cast<std::size_t>(c)].prev) {
    out.pairs.emplace_back(cands[static_cast<std::size_t>(c)].i, cands[static_cast<std::size_t>(c)].j);
  }
  std::reverse(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace graspd::recorder
