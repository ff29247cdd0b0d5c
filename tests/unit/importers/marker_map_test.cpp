// The TOML marker map: defaults, and errors that name the file and the key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "importers/qualisys_import.hpp"

namespace graspd::importers {
namespace {

const std::string kGood = R"(
[take]
subject = "S01"
[arm]
shoulder = "s"
elbow = "e"
[hand]
back = ["b0", "b1", "b2"]
tips = ["t0", "t1", "t2", "t3", "t4"]
middles = ["m0", "m1", "m2", "m3", "m4"]
[object]
name = "cup"
markers = ["o0", "o1"]
)";

core::Result<MarkerMap> read(const std::string& text) {
  const std::string path = std::string(GRASPD_BINARY_DIR) + "/marker-map-test-" + std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << text;
  auto r = read_marker_map(path);
  std::remove(path.c_str());
  return r;
}

std::string error_of(const std::string& text) {
  auto r = read(text);
  return r ? std::string("(no error)") : r.error().message;
}

TEST(MarkerMap, DefaultsAreTheDocumentedOnes) {
  auto m = read(kGood);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->max_gap_frames, kDefaultMaxGapFrames);
  EXPECT_EQ(m->wrist, m->back) << "the wrist defaults to the back-of-hand markers' centroid";
  EXPECT_FALSE(m->spread);
  EXPECT_EQ(m->layout, ObjectLayout::centroid);
  EXPECT_EQ(m->margin_m, 0.0);
}

TEST(MarkerMap, ErrorsNameTheKey) {
  EXPECT_NE(error_of("[take]\nsubject = \"S\"\n").find(": arm.shoulder: missing key"), std::string::npos);
  std::string bad = kGood;
  bad.replace(bad.find("\"t4\""), 4, "");
  bad.replace(bad.find(", ]"), 3, "]");
  EXPECT_NE(error_of(bad).find("hand.tips: expected 5 names, got 4"), std::string::npos) << error_of(bad);
  EXPECT_NE(error_of(kGood + "layout = \"sphere\"\n").find("object.layout: expected"), std::string::npos);
  EXPECT_NE(error_of(kGood + "margin_m = -0.1\n").find("object.margin_m: must be >= 0"), std::string::npos)
      << error_of(kGood + "margin_m = -0.1\n");
  std::string one_spread = kGood;
  one_spread.replace(one_spread.find("[object]"), 8, "flat_spread_m = 0.15\n[object]");
  EXPECT_NE(error_of(one_spread).find("hand.fist_spread_m: missing"), std::string::npos) << error_of(one_spread);
  EXPECT_NE(error_of("[take\n").find(" line 1 column "), std::string::npos) << error_of("[take\n");
}

TEST(MarkerMap, RectangleCornersPutTheCentreInTheMiddleOfTheDiagonal) {
  auto m = read(kGood);
  ASSERT_TRUE(m);
  m->layout = ObjectLayout::rectangle_corners;
  m->thickness_m = 0.05;
  // Three corners of a 0.30 × 0.20 rectangle in the z = 0.1 plane; the corner at (0, 0) is the right angle.
  const auto b = object_box_from_markers({{0.3, 0.0, 0.1}, {0.0, 0.0, 0.1}, {0.0, 0.2, 0.1}}, *m);
  EXPECT_NEAR(b.center_m.x, 0.15, 1e-12);
  EXPECT_NEAR(b.center_m.y, 0.10, 1e-12);
  EXPECT_NEAR(b.size_m.x, 0.30, 1e-12);
  EXPECT_NEAR(b.size_m.y, 0.20, 1e-12);
  EXPECT_NEAR(b.size_m.z, 0.05, 1e-12) << "the thickness where the markers span nothing";
}

}  // namespace
}  // namespace graspd::importers
