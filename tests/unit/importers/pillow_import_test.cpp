// The real dfki-pillow take (tests/fixtures/dfki-pillow) through the Qualisys importer: its reaches are found by
// themselves, each runs from away from the pillow to a close approach, and no frame carries an invented hand.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "importers/qualisys_import.hpp"

namespace graspd::importers {
namespace {

const std::string kDir = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/dfki-pillow/";

const ImportResult& pillow() {
  static const ImportResult r = [] {
    auto x = import_qualisys_files(kDir + "recording.tsv", kDir + "pillow.toml");
    EXPECT_TRUE(x) << x.error().message;
    return x ? std::move(x.value()) : ImportResult{};
  }();
  return r;
}

TEST(PillowImport, FindsAboutTwentyOneReachesEachWithACloseApproach) {
  const ImportResult& r = pillow();
  ASSERT_GE(r.sequences.size(), 18u);
  ASSERT_LE(r.sequences.size(), 24u);
  std::set<std::string> ids;
  core::Nanos previous_end = -1;
  for (const matcher::FrameSequence& s : r.sequences) {
    ASSERT_GT(s.frames.size(), 100u) << s.id;
    EXPECT_TRUE(ids.insert(s.id).second) << s.id;
    EXPECT_EQ(s.object_name, "pillow");
    EXPECT_GT(s.frames.front().t_ns, previous_end) << s.id << " starts after the previous one ends";
    previous_end = s.frames.back().t_ns;
    double closest = 1e9;
    for (const matcher::FrameRecord& f : s.frames)
      closest = std::min(closest, core::distance(f.effector_m, s.object.center_m));
    const double first = core::distance(s.frames.front().effector_m, s.object.center_m);
    EXPECT_LT(closest, 0.30) << s.id << ": the wrist comes within 0.30 m of the pillow's centre";
    EXPECT_GT(first - closest, 0.10) << s.id << ": it starts at least 0.10 m farther away than its closest approach";
  }
  EXPECT_EQ(r.report.sequences.size(), r.sequences.size());
}

TEST(PillowImport, EveryFrameHasAMeasuredHandAndTheDropoutsAreCounted) {
  const ImportResult& r = pillow();
  ASSERT_FALSE(r.sequences.empty());
  EXPECT_EQ(r.report.frames_in_take, 6000u);
  EXPECT_GT(r.report.frames_usable, 5000u);
  EXPECT_LT(r.report.frames_usable, 6000u);
  EXPECT_LE(r.report.frames_in_take - r.report.frames_usable, r.report.gaps.frames_left)
      << "a frame is unusable only where a marker's gap was left unfilled";
  EXPECT_GT(r.report.frames_dropped(), 0u) << "the thumb tip's long gaps fall inside the reaches";
  const std::vector<std::string>& names = r.sequences[0].joint_names;
  ASSERT_EQ(names.size(), 10u);
  for (const matcher::FrameSequence& s : r.sequences) {
    for (const matcher::FrameRecord& f : s.frames) {
      ASSERT_EQ(f.hand_rad.size(), 10u);
      ASSERT_TRUE(f.keypoints_m);
      ASSERT_TRUE(f.positions);
      for (double a : f.hand_rad) ASSERT_TRUE(std::isfinite(a));
      ASSERT_TRUE(std::isfinite(f.cf));
    }
  }
  EXPECT_TRUE(r.report.spread.estimated) << "the map gives no flat/fist spreads";
}

TEST(PillowImport, AMapNamingAMarkerTheTakeLacksIsRefusedNamingTheKey) {
  auto map = read_marker_map(kDir + "pillow.toml");
  ASSERT_TRUE(map) << map.error().message;
  map->tips[2] = "middle_tip_typo";
  auto take = read_qualisys_tsv(kDir + "recording.tsv");
  ASSERT_TRUE(take) << take.error().message;
  auto r = import_qualisys(std::move(take.value()), *map);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("hand.tips: \"middle_tip_typo\" is not in MARKER_NAMES"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace graspd::importers
