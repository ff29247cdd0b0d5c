// Layer 1 of the move tree: a nanoflann KD-tree over a contiguous range of the tree's 9-D arm features, with
// searches that collect every candidate that can be the exact answer (the caller re-checks distances exactly).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "core/result.hpp"
#include "matcher/bytes.hpp"
#include "matcher/tag.hpp"

namespace graspd::matcher::detail {

struct Candidate {
  std::uint32_t index;  // global tag index
  double distance_sq;   // as summed by feature_distance_sq
};

// Collects candidates for the nearest neighbour (with ties) or for a radius. Distances are squared and computed
// exactly as feature_distance_sq; the small slack only covers rounding in the tree's pruning bounds.
class CandidateSet {
 public:
  // nearest == true: keep only points that can tie the best one; false: keep all within the bound.
  void reset(double bound_sq, bool nearest) {
    limit_ = inflate(bound_sq);
    best_ = limit_;
    nearest_ = nearest;
    k_ = 0;
    items_.clear();
  }
  // Keeps the k nearest (a max-heap on distance until sorted by the caller); k > 0.
  void reset_k(std::size_t k) {
    limit_ = std::numeric_limits<double>::infinity();
    best_ = limit_;
    nearest_ = false;
    k_ = k;
    items_.clear();
  }
  double worstDist() const { return limit_; }
  bool full() const { return true; }
  bool addPoint(double d2, std::uint32_t local);
  void set_base(std::uint32_t base) { base_ = base; }
  const std::vector<Candidate>& items() const { return items_; }

  static double inflate(double d2) { return d2 * (1.0 + 1e-9) + 1e-15; }

 private:
  double limit_ = 0.0;
  double best_ = 0.0;
  bool nearest_ = true;
  std::size_t k_ = 0;
  std::uint32_t base_ = 0;
  std::vector<Candidate> items_;
};

class KdIndex {
 public:
  KdIndex();
  ~KdIndex();
  KdIndex(KdIndex&&) noexcept;
  KdIndex& operator=(KdIndex&&) noexcept;

  // Builds over features[begin*9, end*9) (the pointer must outlive the index).
  static KdIndex build(const double* features, std::uint32_t begin, std::uint32_t end, std::size_t leaf_max_size);
  // Appends the index (range, bounding box, permutation, nodes) at an 8-byte boundary.
  void serialize(ByteWriter& out) const;
  // Reads what serialize wrote, against features of `tag_count` tags; errors name the offset.
  static core::Result<KdIndex> parse(ByteReader& in, const double* features, std::uint64_t tag_count);

  std::uint32_t begin() const { return begin_; }
  std::uint32_t end() const { return end_; }
  std::size_t node_count() const;
  std::size_t memory_bytes() const;

  // Adds to `out` (which the caller reset) the candidates for query q.
  void search(const double* q, CandidateSet& out) const;
  // The same with nanoflann's approximation: a branch is skipped unless it may hold a point nearer than the current
  // bound / (1 + eps) (eps 0: exact).
  void search(const double* q, CandidateSet& out, float eps) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint32_t begin_ = 0;
  std::uint32_t end_ = 0;
};

}  // namespace graspd::matcher::detail
