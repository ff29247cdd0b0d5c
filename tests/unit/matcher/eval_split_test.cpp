// The evaluation's split of its figures (matcher/eval.hpp): by the move tree's path at the frame (main, no tag
// within τ, cf band empty), by whether the band overrode nearest-neighbour, clip flicker beside tag flicker, by
// object, and the tree parameters it is given.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "core/hand_model.hpp"
#include "core/subject.hpp"
#include "matcher/eval.hpp"

namespace graspd::matcher {
namespace {

EvalSubjects one_subject() {
  auto s = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  EXPECT_TRUE(s.ok()) << s.error().message;
  auto m = core::HandModel::create(*s);
  EXPECT_TRUE(m.ok()) << m.error().message;
  return {{"S1", EvalSubject{*m, s->hand}}};
}

// `n` frames 10 ms apart, the wrist at wrist(i), shoulder and elbow fixed, every joint at 0.2 rad, the given cf;
// the keypoints are not scored here (they only feed the fingertip error), so they stay at the origin.
EvalClip make_clip(const std::string& id, int n, double cf, const std::function<core::Vec3(int)>& wrist,
                   const std::string& object = "box") {
  EvalClip c;
  c.id = id;
  c.subject = "S1";
  c.object = {{5.0, 5.0, 0.0}, {0.1, 0.1, 0.1}};  // far from every wrist: the far zone throughout
  c.object_name = object;
  for (int i = 0; i < n; ++i) {
    EvalFrame f;
    f.t_ns = 1'000'000'000 + static_cast<core::Nanos>(i) * 10'000'000;
    f.arm = {{0.0, 0.0, 1.4}, {0.05, -0.1, 1.15}, wrist(i)};
    f.angles_rad.assign(22, 0.2);
    f.cf = cf;
    c.frames.push_back(std::move(f));
  }
  return c;
}

core::Vec3 reach_x(int i) { return {0.10 + 0.001 * i, -0.30, 1.00}; }
core::Vec3 reach_y(int i) { return {0.11, -0.30 + 0.001 * i, 1.00}; }
core::Vec3 reach_then_turn(int i) { return i <= 10 ? reach_x(i) : reach_y(i - 10); }

const Metrics& path_of(const EvalReport& r, Method m, Path p) {
  return r.methods[static_cast<int>(m)].paths[static_cast<int>(p)];
}

TEST(EvalSplit, AClipOutsideTheFarBandGoesThroughTheEmptyBandFallback) {
  // cf 0.3 everywhere and the far zone's band is cf >= 0.5: C2 is empty at every frame. C1 is not (same motion),
  // but at each clip's first frame, whose velocity is zero: 1 from every tag's, beyond τ = 0.6.
  std::vector<EvalClip> clips = {make_clip("A", 30, 0.3, reach_x), make_clip("B", 30, 0.3, reach_x)};
  auto r = evaluate(clips, one_subject(), EvalOptions{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Metrics& tree = r->methods[static_cast<int>(Method::move_tree)].all;
  EXPECT_EQ(tree.fallback_frames, 60u);
  EXPECT_EQ(tree.no_tag_within_tau_frames, 2u);
  EXPECT_EQ(r->methods[static_cast<int>(Method::nearest)].all.fallback_frames, 2u);
  for (Method m : {Method::move_tree, Method::nearest, Method::distance}) {
    EXPECT_EQ(path_of(*r, m, Path::band_empty).frames, 58u) << method_name(m);
    EXPECT_EQ(path_of(*r, m, Path::no_tag_within_tau).frames, 2u) << method_name(m);
    EXPECT_EQ(path_of(*r, m, Path::main).frames, 0u) << method_name(m);
    // Nearest-neighbour chose a cf 0.3 tag, outside the far band, at every frame: the band overrode it.
    const MethodReport& report = r->methods[static_cast<int>(m)];
    EXPECT_EQ(report.band_calls[static_cast<int>(BandCall::nearest_outside_band)].frames, 60u) << method_name(m);
    EXPECT_EQ(report.band_calls[static_cast<int>(BandCall::nearest_in_band)].frames, 0u) << method_name(m);
  }
  // The same data with the far band opened down to cf 0.2: the main path throughout.
  EvalOptions wide;
  wide.tree.bands.far.lo = 0.2;
  auto w = evaluate(clips, one_subject(), wide);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(w->methods[0].all.fallback_frames, 2u);  // the first frames
  EXPECT_EQ(path_of(*w, Method::move_tree, Path::main).frames, 58u);
  EXPECT_EQ(w->methods[0].band_calls[static_cast<int>(BandCall::nearest_in_band)].frames, 60u);
}

TEST(EvalSplit, NoTagWithinTheThresholdIsBothTreesFallback) {
  // A reaches along +x, B along +y: the unit velocities are √2 apart (1 at the first frame, whose velocity is
  // zero), beyond τ = 0.6, so C1 falls back for both trees at every frame.
  std::vector<EvalClip> clips = {make_clip("A", 20, 0.8, reach_x), make_clip("B", 20, 0.8, reach_y)};
  auto r = evaluate(clips, one_subject(), EvalOptions{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Metrics& tree = r->methods[static_cast<int>(Method::move_tree)].all;
  const Metrics& nearest = r->methods[static_cast<int>(Method::nearest)].all;
  EXPECT_EQ(tree.no_tag_within_tau_frames, 40u);
  EXPECT_EQ(tree.fallback_frames, 40u);
  EXPECT_EQ(nearest.no_tag_within_tau_frames, 40u);
  EXPECT_EQ(path_of(*r, Method::nearest, Path::no_tag_within_tau).frames, 40u);
  EXPECT_EQ(path_of(*r, Method::move_tree, Path::band_empty).frames, 0u);
  // With τ = 2 every tag is within it: the main path.
  EvalOptions wide;
  wide.live.threshold = 2.0;
  auto w = evaluate(clips, one_subject(), wide);
  ASSERT_TRUE(w.ok()) << w.error().message;
  EXPECT_EQ(path_of(*w, Method::move_tree, Path::main).frames, 40u);
  EXPECT_EQ(w->methods[static_cast<int>(Method::nearest)].all.fallback_frames, 0u);
}

TEST(EvalSplit, ClipFlickerIgnoresMovingOnToTheNextTagOfTheSameClip) {
  // Two clips that reach along +x then turn to +y at frame 10: the chosen tag moves from frame 0 to frame 10 of
  // the other clip once a clip (2 changes), the chosen clip never changes.
  std::vector<EvalClip> same = {make_clip("A", 20, 0.8, reach_then_turn), make_clip("B", 20, 0.8, reach_then_turn)};
  auto r = evaluate(same, one_subject(), EvalOptions{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Metrics& tree = r->methods[static_cast<int>(Method::move_tree)].all;
  EXPECT_EQ(tree.changes, 2u);
  EXPECT_EQ(tree.clip_changes, 0u);
  ASSERT_TRUE(tree.clip_flicker_per_s.has_value());
  EXPECT_EQ(*tree.clip_flicker_per_s, 0.0);
  EXPECT_FALSE(r->methods[static_cast<int>(Method::distance)].all.clip_flicker_per_s.has_value());
  // T turns from +x to +y; X only reaches along +x, Y only along +y. Holding out T, its +x part is answered by X
  // and its +y part by Y: one change of clip. Holding out X (or Y), only T's tag of the same direction fits.
  std::vector<EvalClip> three = {make_clip("T", 20, 0.8, reach_then_turn), make_clip("X", 20, 0.8, reach_x),
                                 make_clip("Y", 20, 0.8, reach_y)};
  auto t = evaluate(three, one_subject(), EvalOptions{});
  ASSERT_TRUE(t.ok()) << t.error().message;
  for (Method m : {Method::move_tree, Method::nearest}) {
    const Metrics& all = t->methods[static_cast<int>(m)].all;
    EXPECT_EQ(all.clip_changes, 1u) << method_name(m);
    EXPECT_NEAR(*all.clip_flicker_per_s, 1.0 / all.seconds, 1e-9) << method_name(m);
  }
}

TEST(EvalSplit, ObjectsAreReportedByTheirNameWithTheirClipsAndFrames) {
  std::vector<EvalClip> clips = {make_clip("A", 20, 0.8, reach_x, "mug"), make_clip("B", 30, 0.8, reach_x, "mug"),
                                 make_clip("C", 25, 0.8, reach_x, "handle")};
  auto r = evaluate(clips, one_subject(), EvalOptions{});
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->objects.size(), 2u);
  EXPECT_EQ(r->objects[0].object, "handle");
  EXPECT_EQ(r->objects[0].clips, 1u);
  EXPECT_EQ(r->objects[1].object, "mug");
  EXPECT_EQ(r->objects[1].clips, 2u);
  for (int m = 0; m < kMethodCount; ++m) {
    EXPECT_EQ(r->objects[0].methods[m].frames, 25u);
    EXPECT_EQ(r->objects[1].methods[m].frames, 50u);
  }
}

TEST(EvalSplit, TheNearScaleDecidesTheRecordedZones) {
  // The box is 5 m away; scaled ×200 about its centre (half-edge 10 m) it holds every wrist: the near zone.
  std::vector<EvalClip> clips = {make_clip("A", 20, 0.3, reach_x), make_clip("B", 20, 0.3, reach_x)};
  EvalOptions o;
  o.tree.zones.near_scale = 200.0;
  auto r = evaluate(clips, one_subject(), o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const MethodReport& tree = r->methods[static_cast<int>(Method::move_tree)];
  EXPECT_EQ(tree.zones[static_cast<int>(Zone::near)].frames, 40u);
  EXPECT_EQ(tree.zones[static_cast<int>(Zone::far)].frames, 0u);
  EXPECT_EQ(tree.all.fallback_frames, tree.all.no_tag_within_tau_frames) << "cf 0.3 is in the near band [0.2, 0.5]";
  EXPECT_EQ(tree.all.fallback_frames, 2u) << "the first frames only: zero velocity";
}

}  // namespace
}  // namespace graspd::matcher
