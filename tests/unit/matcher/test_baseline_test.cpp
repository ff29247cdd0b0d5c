// The evaluation's baselines (matcher/baseline.hpp): a tree without cf pruning answers the nearest tag on the arm
// feature; the distance-only hand interpolates the training set's closed and open hands by the box distance.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "matcher/baseline.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::matcher {
namespace {

Tag tag(const std::string& clip, std::int64_t frame, const core::Vec3& velocity, double cf, double angle) {
  return Tag{clip, frame, ArmComponents{velocity, {0, 1, 0}, {0, 0, -1}}, cf, Handshape{{angle, angle}, std::nullopt}};
}

TEST(BaselineNearest, IgnoresTheZonesBandAndAnswersTheNearestArmFeature) {
  // The nearest tag on the arm has cf 0.9 (far band); the query is inside the box (band cf ≤ 0.1), where b is the
  // only tag within τ = 0.6.
  std::vector<Tag> tags = {tag("a", 0, {1, 0, 0}, 0.9, 0.0), tag("b", 0, {0.9, 0.4359, 0}, 0.05, 1.0),
                           tag("c", 0, {0, 1, 0}, 0.3, 2.0)};
  MatchQuery q;
  q.arm = {{0.95, 0.05, 0}, {0, 1, 0}, {0, 0, -1}};
  q.object = {{0, 0, 0}, {1, 1, 1}};
  q.effector_m = {0, 0, 0};
  auto pruned = MoveTree::build(tags);
  auto plain = MoveTree::build(tags, nearest_neighbour_params({}));
  ASSERT_TRUE(pruned.ok() && plain.ok());
  const MatchAnswer with_bands = pruned->match(q);
  const MatchAnswer without = plain->match(q);
  EXPECT_EQ(pruned->clip(with_bands.tag), "b");  // the inside band's only tag
  EXPECT_EQ(plain->clip(without.tag), "a");
  EXPECT_FALSE(without.fallback);
  // Whatever the threshold, even one no tag is within.
  EXPECT_EQ(plain->clip(plain->match(q, 0.0).tag), "a");
  EXPECT_EQ(without.zone, Zone::inside);
}

TEST(BaselineDistance, BoxDistanceIsZeroInsideAndEuclideanOutside) {
  const ObjectBox box{{1, 2, 3}, {0.2, 0.4, 0.6}};
  EXPECT_EQ(box_distance({1.05, 2.1, 3.2}, box), 0.0);
  EXPECT_NEAR(box_distance({1.5, 2.0, 3.0}, box), 0.4, 1e-12);
  EXPECT_NEAR(box_distance({1.4, 2.6, 3.0}, box), 0.5, 1e-12);  // 0.3 and 0.4 beyond two faces
}

TEST(BaselineDistance, ClosedAndOpenAreTheMeansOfTheLowestAndHighestCfTags) {
  // Ten tags: cf 0.0 … 0.9, hand angle 10·cf, distance 1 − cf (the hand opens as it is farther).
  std::vector<Tag> tags;
  std::vector<double> distance;
  for (int i = 9; i >= 0; --i) {
    tags.push_back(tag("c" + std::to_string(i), 0, {1, 0, 0}, 0.1 * i, 1.0 * i));
    distance.push_back(0.05 * i);
  }
  auto one = DistanceHand::fit(tags, distance, 0.1);
  ASSERT_TRUE(one.ok()) << one.error().message;
  EXPECT_EQ(one->closed(), (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(one->open(), (std::vector<double>{9.0, 9.0}));
  EXPECT_NEAR(one->d_closed_m(), 0.0, 1e-12);
  EXPECT_NEAR(one->d_open_m(), 0.45, 1e-12);
  auto two = DistanceHand::fit(tags, distance, 0.2);
  ASSERT_TRUE(two.ok());
  EXPECT_NEAR(two->closed()[0], 0.5, 1e-12);
  EXPECT_NEAR(two->open()[1], 8.5, 1e-12);
  EXPECT_NEAR(two->d_open_m(), 0.425, 1e-12);
}

TEST(BaselineDistance, InterpolatesLinearlyBetweenTheTwoDistancesAndClampsBeyond) {
  std::vector<Tag> tags = {tag("x", 0, {1, 0, 0}, 0.0, 0.2), tag("y", 0, {1, 0, 0}, 1.0, 1.0)};
  const std::vector<double> distance = {0.02, 0.22};
  auto h = DistanceHand::fit(tags, distance, 0.5);
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_NEAR(h->at(0.12)[0], 0.6, 1e-12);
  EXPECT_NEAR(h->at(0.07)[1], 0.4, 1e-12);
  EXPECT_EQ(h->at(0.0)[0], 0.2);
  EXPECT_EQ(h->at(5.0)[0], 1.0);
  EXPECT_EQ(h->openness(0.02), 0.0);
  EXPECT_EQ(h->openness(0.22), 1.0);
}

TEST(BaselineDistance, RefusesNoTagsMismatchedSizesAndABadFraction) {
  std::vector<Tag> tags = {tag("x", 0, {1, 0, 0}, 0.0, 0.2)};
  EXPECT_FALSE(DistanceHand::fit({}, {}, 0.1).ok());
  EXPECT_FALSE(DistanceHand::fit(tags, std::vector<double>{}, 0.1).ok());
  EXPECT_FALSE(DistanceHand::fit(tags, std::vector<double>{0.1}, 0.0).ok());
  EXPECT_FALSE(DistanceHand::fit(tags, std::vector<double>{0.1}, 0.6).ok());
  tags.push_back(Tag{"y", 0, {}, 0.5, Handshape{{1.0}, std::nullopt}});
  auto r = DistanceHand::fit(tags, std::vector<double>{0.1, 0.2}, 0.5);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("tag y frame 0"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace graspd::matcher
