// Zones and bands at their boundaries (inclusive, as the conformance reference treats them), with and without a
// grasp margin.
#include <gtest/gtest.h>

#include <limits>

#include "matcher/zones.hpp"

namespace graspd::matcher {
namespace {

const ObjectBox kBox{{0.4, 0.0, 0.9}, {0.08, 0.08, 0.2}};

TEST(Zones, OnTheBoxFaceIsInside) {
  EXPECT_EQ(classify_zone({0.4 + 0.04, 0.0, 0.9}, kBox), Zone::inside);
  EXPECT_EQ(classify_zone({0.4, 0.0, 0.9 - 0.1}, kBox), Zone::inside);
  EXPECT_EQ(classify_zone({0.4 + 0.0400001, 0.0, 0.9}, kBox), Zone::near);
}

TEST(Zones, OnTheScaledBoxFaceIsNearAndBeyondIsFar) {
  const double edge = 1.5 * 0.08 / 2;
  EXPECT_EQ(classify_zone({0.4, edge, 0.9}, kBox), Zone::near);
  EXPECT_EQ(classify_zone({0.4, edge * 1.000001, 0.9}, kBox), Zone::far);
  EXPECT_EQ(classify_zone({0.4, 0.0, 0.9 + 0.3}, kBox), Zone::far);
  ZoneParams wide;
  wide.near_scale = 4.0;
  EXPECT_EQ(classify_zone({0.4, edge * 1.000001, 0.9}, kBox, wide), Zone::near);
}

TEST(Zones, ADegenerateBoxHoldsOnlyItsCentre) {
  const ObjectBox point{{1, 2, 3}, {0, 0, 0}};
  EXPECT_EQ(classify_zone({1, 2, 3}, point), Zone::inside);
  EXPECT_EQ(classify_zone({1, 2, 3.0000001}, point), Zone::far);
}

TEST(Zones, AMarginGrowsTheBoxOnEverySideBeforeItIsScaled) {
  ObjectBox box = kBox;
  box.margin_m = 0.05;
  // Inside: the face moves out by the margin (0.04 + 0.05 on x); near: 1.5 × (0.08 + 0.10) / 2 = 0.135.
  EXPECT_EQ(classify_zone({0.4 + 0.089, 0.0, 0.9}, box), Zone::inside);
  EXPECT_EQ(classify_zone({0.4 + 0.091, 0.0, 0.9}, box), Zone::near);
  EXPECT_EQ(classify_zone({0.4, -0.134, 0.9}, box), Zone::near);
  EXPECT_EQ(classify_zone({0.4, -0.136, 0.9}, box), Zone::far);
  EXPECT_EQ(classify_zone({0.4, 0.0, 0.9 + 0.149}, box), Zone::inside);
  // Without the margin the same points are further out.
  EXPECT_EQ(classify_zone({0.4 + 0.089, 0.0, 0.9}, kBox), Zone::far);
  EXPECT_EQ(classify_zone({0.4, -0.134, 0.9}, kBox), Zone::far);
  EXPECT_EQ(classify_zone({0.4, 0.0, 0.9 + 0.149}, kBox), Zone::near);
}

TEST(Zones, AMarginClassifiesAsTheGrownBoxWithoutOne) {
  ObjectBox box{{0.1, -0.2, 0.7}, {0.025, 0.025, 0.12}, 0.10};
  const ObjectBox grown = grown_box(box);
  EXPECT_EQ(grown.margin_m, 0.0);
  EXPECT_EQ(grown.size_m.x, 0.025 + 0.2);
  EXPECT_EQ(grown.size_m.z, 0.12 + 0.2);
  for (double x = -0.3; x <= 0.5; x += 0.0137) {
    for (double z = 0.4; z <= 1.0; z += 0.0191) {
      const core::Vec3 e{x, -0.2 + 0.3 * (x - 0.1), z};
      ASSERT_EQ(classify_zone(e, box), classify_zone(e, grown)) << x << " " << z;
    }
  }
}

TEST(Zones, MarginProblemsNameWhatIsWrong) {
  EXPECT_FALSE(margin_problem(0.0));
  EXPECT_FALSE(margin_problem(0.1));
  EXPECT_EQ(margin_problem(-0.01), "must be >= 0 m");
  EXPECT_EQ(margin_problem(std::numeric_limits<double>::quiet_NaN()), "must be a finite number");
  EXPECT_EQ(margin_problem(std::numeric_limits<double>::infinity()), "must be a finite number");
}

TEST(Bands, EdgesAreInTheBandAndTheGapGrowsOutside) {
  const BandParams b;
  EXPECT_EQ(band_gap(0.1, b.inside), 0.0);
  EXPECT_GT(band_gap(0.1000001, b.inside), 0.0);
  EXPECT_EQ(band_gap(-5.0, b.inside), 0.0);
  EXPECT_EQ(band_gap(0.2, b.near), 0.0);
  EXPECT_EQ(band_gap(0.5, b.near), 0.0);
  EXPECT_EQ(band_gap(0.5, b.far), 0.0);
  EXPECT_DOUBLE_EQ(band_gap(0.1, b.near), 0.1);
  EXPECT_DOUBLE_EQ(band_gap(0.7, b.near), 0.7 - 0.5);
  EXPECT_DOUBLE_EQ(band_gap(0.3, b.far), 0.2);
  EXPECT_EQ(band_gap(7.0, b.far), 0.0);
}

TEST(Zones, NamesRoundTrip) {
  for (Zone z : {Zone::far, Zone::near, Zone::inside}) EXPECT_EQ(zone_from_name(zone_name(z)), z);
  EXPECT_FALSE(zone_from_name("middle"));
}

}  // namespace
}  // namespace graspd::matcher
