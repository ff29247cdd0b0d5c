// Zones and bands at their boundaries (inclusive, as the conformance reference treats them).
#include <gtest/gtest.h>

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
