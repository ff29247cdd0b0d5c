// The move tree's KD-tree query gives exactly the brute-force answer of the rule in docs/tags-and-queries.md:
// randomized over thousands of queries (fixed seeds), plus ties, zero vectors, band edges, empty bands and τ edge
// cases.
#include <gtest/gtest.h>

#include <random>

#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"

namespace graspd::matcher {
namespace {

const ObjectBox kBox{{0.4, 0.0, 0.9}, {0.08, 0.08, 0.2}};

MatchQuery query_at(const ArmComponents& arm, double k) {  // k: effector at k × half the box size from its centre
  return {arm, {0.4 + k * 0.04, 0.0 + k * 0.04 * 0.5, 0.9 + k * 0.1 * 0.3}, kBox};
}

core::Vec3 gauss3(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return {n(rng), n(rng), n(rng)};
}

// Checks one query against the brute-force definition over the original tags and over the tree's own storage.
void expect_same(const MoveTree& tree, const std::vector<Tag>& tags, const MatchQuery& q, double tau,
                 const TreeParams& params) {
  const MatchAnswer got = tree.match(q, tau);
  const MatchAnswer want = brute_force_match(tags, q, tau, params);
  ASSERT_TRUE(got.found);
  ASSERT_TRUE(want.found);
  ASSERT_EQ(tree.clip(got.tag), tags[want.tag].clip) << "tau " << tau;
  ASSERT_EQ(tree.frame(got.tag), tags[want.tag].frame) << "tau " << tau;
  ASSERT_EQ(got.distance, want.distance);
  ASSERT_EQ(got.zone, want.zone);
  ASSERT_EQ(got.fallback, want.fallback);
  ASSERT_EQ(got.c1_all, want.c1_all);
  ASSERT_EQ(got.c2_gap, want.c2_gap);
  const MatchAnswer scan = tree.match_brute_force(tree.feature_of(q.arm), tree.zone_of(q), tau);
  ASSERT_EQ(scan.tag, got.tag);
  ASSERT_EQ(scan.fallback, got.fallback);
}

MoveTree build(std::vector<Tag> tags, const TreeParams& p = {}) {
  auto t = MoveTree::build(std::move(tags), p);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::move(t.value());
}

TEST(MoveTreeQuery, MatchesBruteForceOnClusteredSyntheticTags) {
  const std::vector<Tag> tags = synthetic_tags(3000, 11);
  TreeParams p;
  p.block_size = 50;  // many cf blocks, so the fallback walks several of them
  const MoveTree tree = build(tags, p);
  std::mt19937_64 rng(12);
  std::uniform_int_distribution<std::size_t> pick(0, tags.size() - 1);
  const double taus[] = {0.0, 0.02, 0.1, 0.3, 0.6, 1.5, 10.0};
  const double ks[] = {0.3, 1.0, 1.2, 1.5, 2.5, 6.0};
  for (int i = 0; i < 3000; ++i) {
    const double noise = (i % 5) * 0.05;
    const MatchQuery q = query_at(perturbed_arm(rng, tags[pick(rng)], noise), ks[i % 6]);
    expect_same(tree, tags, q, taus[i % 7], p);
  }
}

// Gaussian arms, cf on a 0.05 grid (so many tags sit on band edges), duplicated features across clips (ties)
// and some zero components.
std::vector<Tag> awkward_tags(std::uint64_t seed, std::size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> grid(0, 20);
  std::uniform_int_distribution<int> coin(0, 9);
  std::vector<Tag> tags;
  for (std::size_t i = 0; i < n; ++i) {
    Tag t;
    t.clip = "S" + std::to_string(i % 13) + "-t" + std::to_string(i % 7);
    t.frame = static_cast<std::int64_t>(i);
    if (i > 0 && coin(rng) < 3) {
      t.arm = tags[i / 2].arm;  // an exact duplicate feature
    } else {
      t.arm = {gauss3(rng), gauss3(rng), gauss3(rng)};
      if (coin(rng) == 0) t.arm.velocity = {};
      if (coin(rng) == 0) t.arm.pole = {};
    }
    t.cf = grid(rng) * 0.05;
    t.hand.angles_rad.assign(18, t.cf);
    tags.push_back(t);
  }
  return tags;
}

TEST(MoveTreeQuery, MatchesBruteForceWithTiesZeroVectorsAndBandEdges) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const std::vector<Tag> tags = awkward_tags(seed, 700);
    TreeParams params;
    params.block_size = seed == 1 ? 2048 : (seed == 2 ? 16 : 1);
    const MoveTree tree = build(tags, params);
    std::mt19937_64 rng(seed + 100);
    std::uniform_int_distribution<std::size_t> pick(0, tags.size() - 1);
    std::normal_distribution<double> n(0.0, 0.1);
    for (int i = 0; i < 1500; ++i) {
      ArmComponents arm = tags[pick(rng)].arm;
      if (i % 3 != 0) arm = {arm.velocity + gauss3(rng) * 0.2, arm.pole + gauss3(rng) * 0.2, arm.forearm};
      if (i % 11 == 0) arm = {};
      const double tau = (i % 4 == 0) ? 0.0 : std::abs(n(rng)) * 10;
      expect_same(tree, tags, query_at(arm, 0.5 + (i % 9) * 0.3), tau, params);
    }
  }
}

TEST(MoveTreeQuery, EmptyBandsFallBackToTheNearestCfOnBothSides) {
  // Near band [0.25, 0.5] holds no tag; cf 0 and 0.75 are exactly 0.25 away from it, so both count.
  TreeParams p;
  p.bands.near = {0.25, 0.5};
  p.bands.far = {0.875, std::numeric_limits<double>::infinity()};
  p.block_size = 10;
  std::vector<Tag> tags = awkward_tags(7, 400);
  for (std::size_t i = 0; i < tags.size(); ++i) tags[i].cf = (i % 3 == 0) ? 0.0 : 0.75;
  const MoveTree tree = build(tags, p);
  const TreeStats s = tree.stats();
  int near_parts = 0;
  for (const auto& part : s.parts) near_parts += part.role == "near" && part.kind == "fallback";
  EXPECT_EQ(near_parts, 2);
  std::mt19937_64 rng(8);
  std::uniform_int_distribution<std::size_t> pick(0, tags.size() - 1);
  bool saw_low = false, saw_high = false;
  for (int i = 0; i < 1200; ++i) {
    const ArmComponents base = tags[pick(rng)].arm;
    const ArmComponents arm{base.velocity + gauss3(rng) * 0.3, base.pole, base.forearm + gauss3(rng) * 0.3};
    const MatchQuery q = query_at(arm, (i % 3 == 0) ? 1.2 : (i % 3 == 1 ? 0.5 : 4.0));
    const double tau = (i % 2) ? 0.01 : 0.8;
    expect_same(tree, tags, q, tau, p);
    const MatchAnswer a = tree.match(q, tau);
    if (a.zone == Zone::near) {
      EXPECT_TRUE(a.fallback);
      (tree.cf(a.tag) == 0.0 ? saw_low : saw_high) = true;
    }
  }
  EXPECT_TRUE(saw_low);
  EXPECT_TRUE(saw_high);
}

TEST(MoveTreeQuery, AllTagsOutsideThresholdIsAFallbackToTheNearestInBand) {
  std::vector<Tag> tags = awkward_tags(9, 200);
  const MoveTree tree = build(tags);
  const MatchQuery q = query_at({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, 0.2);  // inside
  const MatchAnswer a = tree.match(q, 0.0);
  EXPECT_TRUE(a.c1_all);
  EXPECT_TRUE(a.fallback);
  EXPECT_EQ(a.zone, Zone::inside);
  EXPECT_LE(tree.cf(a.tag), 0.1);
  expect_same(tree, tags, q, 0.0, {});
}

TEST(MoveTreeQuery, TiesGoToTheLowestClipIdAsAStringThenTheLowestFrame) {
  std::vector<Tag> tags;
  const ArmComponents arm{{1, 2, 3}, {0, 1, 0}, {0, 0, -1}};
  for (const auto& [clip, frame] : std::vector<std::pair<std::string, int>>{
           {"S9", 0}, {"S10", 40}, {"S10", 20}, {"S2", 10}, {"S10", 30}}) {
    tags.push_back({clip, frame, arm, 0.8, {{0.1, 0.2}, std::nullopt}});
  }
  const MoveTree tree = build(tags);
  const MatchAnswer a = tree.match(query_at(arm, 9.0), 0.1);
  EXPECT_FALSE(a.fallback);
  EXPECT_EQ(a.distance, 0.0);
  EXPECT_EQ(tree.clip(a.tag), "S10");  // "S10" < "S2" < "S9" as strings
  EXPECT_EQ(tree.frame(a.tag), 20);
}

TEST(MoveTreeQuery, ThresholdIsInclusiveAndZeroDistanceMatchesAtZeroThreshold) {
  std::vector<Tag> tags = awkward_tags(4, 50);
  for (Tag& t : tags) t.cf = 0.9;
  const MoveTree tree = build(tags);
  const MatchQuery exact = query_at(tags[17].arm, 9.0);
  const MatchAnswer a = tree.match(exact, 0.0);
  EXPECT_FALSE(a.fallback);
  EXPECT_EQ(a.distance, 0.0);
  // A threshold exactly equal to the nearest distance keeps that tag in C1.
  const MatchQuery off = query_at({{0.3, -1, 2}, {1, 1, 0}, {0, 1, 1}}, 9.0);
  const MatchAnswer nearest = tree.match(off, 100.0);
  const MatchAnswer edge = tree.match(off, nearest.distance);
  EXPECT_FALSE(edge.fallback);
  EXPECT_EQ(edge.tag, nearest.tag);
  EXPECT_TRUE(tree.match(off, std::nextafter(nearest.distance, 0.0)).c1_all);
}

TEST(MoveTreeQuery, EmptyTreeFindsNothingAndSingleTagAlwaysAnswers) {
  const MoveTree empty = build({});
  EXPECT_FALSE(empty.match(query_at({}, 0.0), 0.5).found);
  std::vector<Tag> one = awkward_tags(5, 1);
  const MoveTree tree = build(one);
  for (double k : {0.1, 1.3, 9.0}) expect_same(tree, one, query_at({{0, 0, 1}, {}, {1, 0, 0}}, k), 0.3, {});
}

TEST(MoveTreeBuild, RejectsDuplicatesNonFiniteValuesAndMixedHandSizes) {
  std::vector<Tag> tags = awkward_tags(6, 5);
  std::vector<Tag> dup = tags;
  dup.push_back(tags[2]);
  auto r = MoveTree::build(dup);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("duplicate"), std::string::npos);
  std::vector<Tag> nan = tags;
  nan[3].cf = std::nan("");
  r = MoveTree::build(nan);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("frame 3"), std::string::npos) << r.error().message;
  std::vector<Tag> mixed = tags;
  mixed[1].hand.angles_rad.resize(22);
  r = MoveTree::build(mixed);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("hand angles"), std::string::npos);
}

TEST(MoveTreeQuery, WeightedDistancesMatchBruteForce) {
  TreeParams p;
  p.weights = {0.2, 1.0, 3.0};
  const std::vector<Tag> tags = synthetic_tags(800, 21);
  const MoveTree tree = build(tags, p);
  std::mt19937_64 rng(22);
  std::uniform_int_distribution<std::size_t> pick(0, tags.size() - 1);
  for (int i = 0; i < 500; ++i) {
    expect_same(tree, tags, query_at(perturbed_arm(rng, tags[pick(rng)], 0.2), 0.5 * (i % 7)), 0.4, p);
  }
}


// A tag whose feature and cf equal another's, later in (clip, frame) order, can never be an answer; the builder
// drops it (an arm held still gives thousands of them), and every answer stays the brute-force one over all tags.
TEST(MoveTreeBuild, TagsShadowedByAnIdenticalTagAreDroppedAndAnswersStayTheSame) {
  const std::vector<Tag> base = synthetic_tags(1500, 5);
  std::vector<Tag> tags = base;
  std::mt19937_64 rng(6);
  std::size_t shadowed = 0, kept_variants = 0;
  for (int i = 0; i < 300; ++i) {
    Tag copy = base[static_cast<std::size_t>(i) * 5];  // 300 different tags
    copy.clip = (i % 2 ? "A-dup-" : "Z-dup-") + std::to_string(i);  // before and after the original in id order
    copy.hand.angles_rad.assign(copy.hand.angles_rad.size(), 0.01 * i);  // another hand: a wrong pick would show
    if (i % 3 == 0) {
      copy.cf = std::min(1.0, copy.cf + 0.05);  // the same arm with another cf is a tag of its own
      ++kept_variants;
    } else {
      ++shadowed;
    }
    tags.push_back(copy);
  }
  for (int i = 0; i < 40; ++i) {  // a still arm: zero velocity, once as 0.0 and once as -0.0
    Tag still = base[static_cast<std::size_t>(i)];
    still.clip = "M-still-" + std::to_string(i);
    still.arm.velocity = {};
    tags.push_back(still);
    still.clip = "N-still-" + std::to_string(i);
    still.arm.velocity = {-0.0, 0.0, -0.0};
    tags.push_back(still);
    ++shadowed;
  }
  TreeParams params;
  params.block_size = 64;
  const MoveTree tree = build(tags, params);
  EXPECT_EQ(tree.size(), tags.size() - shadowed) << kept_variants << " same-arm tags with another cf must stay";
  const double taus[] = {0.0, 0.05, 0.3, 0.6, 5.0};
  for (int i = 0; i < 1500; ++i) {
    const Tag& near = tags[base.size() + static_cast<std::size_t>(i) % (tags.size() - base.size())];
    ArmComponents arm = near.arm;
    if (i % 2) arm = {arm.velocity + gauss3(rng) * 0.05, arm.pole + gauss3(rng) * 0.05, arm.forearm};
    expect_same(tree, tags, query_at(arm, 0.5 + (i % 9) * 0.3), taus[i % 5], params);
  }
}

}  // namespace
}  // namespace graspd::matcher
