// The nanoflann KD-tree of one feature range: build, (de)serialisation of its nodes, candidate search.
#include "matcher/kd_index.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <string>

#include <nanoflann.hpp>

namespace graspd::matcher::detail {

namespace {

struct RangeAdaptor {
  const double* features = nullptr;
  std::uint32_t begin = 0;
  std::uint32_t count = 0;
  const double* point(std::size_t i) const { return features + (begin + i) * kFeatureDims; }
  std::size_t kdtree_get_point_count() const { return count; }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return point(i)[d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

// The leaf distance is feature_distance_sq itself, so leaf distances equal the brute-force ones bit for bit.
struct SequentialL2 {
  using ElementType = double;
  using DistanceType = double;
  const RangeAdaptor& data;
  explicit SequentialL2(const RangeAdaptor& d) : data(d) {}
  double evalMetric(const double* a, std::uint32_t i, std::size_t) const { return feature_distance_sq(a, data.point(i)); }
  template <class U, class V>
  double accum_dist(U a, V b, std::size_t) const { return (a - b) * (a - b); }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<SequentialL2, RangeAdaptor, kFeatureDims, std::uint32_t>;
using Node = Tree::Node;

constexpr std::uint32_t kMaxDepth = 512;

struct StoredNode {  // 32 bytes, preorder; child index 0 = none (the root is 0, children come after parents)
  std::uint32_t child1;
  std::uint32_t child2;
  std::uint32_t a;  // leaf: left; split: dimension
  std::uint32_t b;  // leaf: right
  double low;
  double high;
};
static_assert(sizeof(StoredNode) == 32);

}  // namespace

struct KdIndex::Impl {
  RangeAdaptor adaptor;
  std::unique_ptr<Tree> tree;
  std::vector<Node> nodes;  // when parsed: the nodes the tree points into
};

bool CandidateSet::addPoint(double d2, std::uint32_t local) {
  const std::uint32_t index = base_ + local;
  if (k_ > 0) {
    auto farther = [](const Candidate& a, const Candidate& b) { return a.distance_sq < b.distance_sq; };
    if (items_.size() < k_) {
      items_.push_back({index, d2});
      std::push_heap(items_.begin(), items_.end(), farther);
      if (items_.size() == k_) limit_ = items_.front().distance_sq;
    } else if (d2 < items_.front().distance_sq) {
      std::pop_heap(items_.begin(), items_.end(), farther);
      items_.back() = {index, d2};
      std::push_heap(items_.begin(), items_.end(), farther);
      limit_ = items_.front().distance_sq;
    }
    return true;
  }
  if (!nearest_) {
    if (d2 <= limit_) items_.push_back({index, d2});
    return true;
  }
  if (d2 < best_) {
    best_ = d2;
    limit_ = std::min(limit_, inflate(d2));
    std::erase_if(items_, [this](const Candidate& c) { return c.distance_sq > limit_; });
  }
  if (d2 <= limit_) items_.push_back({index, d2});
  return true;
}

KdIndex::KdIndex() = default;
KdIndex::~KdIndex() = default;
KdIndex::KdIndex(KdIndex&&) noexcept = default;
KdIndex& KdIndex::operator=(KdIndex&&) noexcept = default;

KdIndex KdIndex::build(const double* features, std::uint32_t begin, std::uint32_t end, std::size_t leaf_max_size) {
  KdIndex k;
  k.impl_ = std::make_unique<Impl>();
  k.begin_ = begin;
  k.end_ = end;
  k.impl_->adaptor = {features, begin, end - begin};
  k.impl_->tree = std::make_unique<Tree>(kFeatureDims, k.impl_->adaptor,
                                         nanoflann::KDTreeSingleIndexAdaptorParams(leaf_max_size));
  return k;
}

std::size_t KdIndex::node_count() const {
  if (!impl_ || !impl_->tree->root_node) return 0;
  std::size_t n = 0;
  std::vector<const Node*> stack{impl_->tree->root_node};
  while (!stack.empty()) {
    const Node* node = stack.back();
    stack.pop_back();
    ++n;
    if (node->child1) stack.push_back(node->child1);
    if (node->child2) stack.push_back(node->child2);
  }
  return n;
}

std::size_t KdIndex::memory_bytes() const {
  if (!impl_) return 0;
  return impl_->tree->vAcc.size() * sizeof(std::uint32_t) + node_count() * sizeof(Node);
}

void KdIndex::serialize(ByteWriter& out) const {
  const Tree& t = *impl_->tree;
  std::vector<StoredNode> stored;
  if (t.root_node) {
    // Preorder with an explicit stack; a node's children are patched in when they are emitted.
    std::vector<std::pair<const Node*, std::size_t>> stack{{t.root_node, 0}};  // node, parent slot + 1 (0: root)
    while (!stack.empty()) {
      auto [node, parent] = stack.back();
      stack.pop_back();
      const auto self = static_cast<std::uint32_t>(stored.size());
      if (parent != 0) {
        StoredNode& p = stored[(parent - 1) / 2];
        ((parent - 1) % 2 == 0 ? p.child1 : p.child2) = self;
      }
      StoredNode s{};
      if (!node->child1 && !node->child2) {
        s.a = static_cast<std::uint32_t>(node->node_type.lr.left);
        s.b = static_cast<std::uint32_t>(node->node_type.lr.right);
      } else {
        s.a = static_cast<std::uint32_t>(node->node_type.sub.divfeat);
        s.low = node->node_type.sub.divlow;
        s.high = node->node_type.sub.divhigh;
      }
      stored.push_back(s);
      if (node->child2) stack.push_back({node->child2, std::size_t{self} * 2 + 2});
      if (node->child1) stack.push_back({node->child1, std::size_t{self} * 2 + 1});
    }
  }
  out.align(8);
  out.put<std::uint32_t>(begin_);
  out.put<std::uint32_t>(end_);
  out.put<std::uint64_t>(stored.size());
  for (int d = 0; d < kFeatureDims; ++d) {
    const bool has = !t.vAcc.empty() && t.root_node;
    out.put<double>(has ? t.root_bbox[d].low : 0.0);
    out.put<double>(has ? t.root_bbox[d].high : 0.0);
  }
  out.put_span(std::span<const std::uint32_t>(t.vAcc));
  out.align(8);
  out.put_span(std::span<const StoredNode>(stored));
}

namespace {

core::Error parse_error(const ByteReader& in, const std::string& what) {
  return core::make_error("KD index at offset " + std::to_string(in.failed_at()) + ": " + what);
}

core::Error bad_node(std::size_t offset, std::size_t i, const std::string& what) {
  return core::make_error("KD index node " + std::to_string(i) + " at offset " +
                          std::to_string(offset + i * sizeof(StoredNode)) + ": " + what);
}

// Checks the stored nodes form a tree over [0, count): children after parents, each referenced once, leaves
// inside the range, bounded depth.
core::Status check_nodes(std::span<const StoredNode> nodes, std::uint32_t count, std::size_t offset) {
  std::vector<std::uint32_t> depth(nodes.size(), 0);
  std::vector<std::uint8_t> refs(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const StoredNode& n = nodes[i];
    if (i != 0 && refs[i] != 1) return bad_node(offset, i, "not referenced exactly once");
    const bool leaf = n.child1 == 0 && n.child2 == 0;
    if (leaf) {
      if (n.a > n.b || n.b > count) return bad_node(offset, i, "leaf range outside the points");
      continue;
    }
    if (n.child1 == 0 || n.child2 == 0) return bad_node(offset, i, "split node with one child");
    if (n.a >= static_cast<std::uint32_t>(kFeatureDims)) return bad_node(offset, i, "split dimension out of range");
    for (const std::uint32_t c : {n.child1, n.child2}) {
      if (c <= i || c >= nodes.size()) return bad_node(offset, i, "child index out of order");
      if (++refs[c] > 1) return bad_node(offset, i, "child shared with another node");
      depth[c] = depth[i] + 1;
      if (depth[c] > kMaxDepth) return bad_node(offset, i, "tree too deep");
    }
  }
  return core::ok_status();
}

}  // namespace

core::Result<KdIndex> KdIndex::parse(ByteReader& in, const double* features, std::uint64_t tag_count) {
  in.align(8);
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
  std::uint64_t node_count = 0;
  std::array<double, 2 * kFeatureDims> box{};
  if (!in.get(begin) || !in.get(end) || !in.get(node_count) || !in.get(box)) return parse_error(in, "truncated header");
  if (begin > end || end > tag_count) return core::make_error("KD index before offset " + std::to_string(in.offset()) +
                                                              ": range outside the tags");
  const std::uint32_t count = end - begin;
  std::span<const std::uint32_t> order;
  if (!in.view(count, order)) return parse_error(in, "truncated permutation");
  const std::size_t order_at = in.offset() - order.size_bytes();
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (order[i] >= count) return core::make_error("KD index permutation at offset " +
                                                   std::to_string(order_at + 4 * i) + ": index out of range");
  }
  in.align(8);
  const std::size_t nodes_at = in.offset();
  std::span<const StoredNode> stored;
  if (node_count > (std::uint64_t{1} << 32) || !in.view(node_count, stored)) return parse_error(in, "truncated nodes");
  if ((count == 0) != stored.empty()) return core::make_error("KD index at offset " + std::to_string(nodes_at) +
                                                              ": node count does not fit the point count");
  if (auto st = check_nodes(stored, count, nodes_at); !st) return st.error();

  KdIndex k;
  k.impl_ = std::make_unique<Impl>();
  k.begin_ = begin;
  k.end_ = end;
  Impl& m = *k.impl_;
  m.adaptor = {features, begin, count};
  m.tree = std::make_unique<Tree>(kFeatureDims, m.adaptor,
                                  nanoflann::KDTreeSingleIndexAdaptorParams(
                                      10, nanoflann::KDTreeSingleIndexAdaptorFlags::SkipInitialBuildIndex));
  Tree& t = *m.tree;
  t.vAcc.assign(order.begin(), order.end());
  m.nodes.resize(stored.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const StoredNode& s = stored[i];
    Node& n = m.nodes[i];
    n.child1 = s.child1 ? &m.nodes[s.child1] : nullptr;
    n.child2 = s.child2 ? &m.nodes[s.child2] : nullptr;
    if (!n.child1) {
      n.node_type.lr.left = s.a;
      n.node_type.lr.right = s.b;
    } else {
      n.node_type.sub.divfeat = static_cast<int>(s.a);
      n.node_type.sub.divlow = s.low;
      n.node_type.sub.divhigh = s.high;
    }
  }
  for (int d = 0; d < kFeatureDims; ++d) t.root_bbox[d] = {box[2 * d], box[2 * d + 1]};
  t.root_node = m.nodes.empty() ? nullptr : &m.nodes[0];
  t.m_size = count;
  t.m_size_at_index_build = count;
  return k;
}

void KdIndex::search(const double* q, CandidateSet& out) const { search(q, out, 0.0f); }

void KdIndex::search(const double* q, CandidateSet& out, float eps) const {

  if (!impl_ || begin_ == end_) return;
  out.set_base(begin_);
  impl_->tree->findNeighbors(out, q, nanoflann::SearchParams(32, eps, false));
}

}  // namespace graspd::matcher::detail
