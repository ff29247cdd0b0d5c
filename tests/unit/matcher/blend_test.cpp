// The blend method: the context of tags and queries, the k nearest tags on the arm feature, the weighted blend of
// the best-scoring tags, the chosen clip followed forward, and the tree file that records all of it (format 2, while
// format 1 trees still load and serve the paper's method).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "matcher/context.hpp"
#include "matcher/live_matcher.hpp"
#include "matcher/tag_io.hpp"
#include "matcher/tagger.hpp"

namespace graspd::matcher {
namespace {

constexpr core::Nanos kFrameNs = 10'000'000;  // 100 Hz
const ObjectBox kBox{{0.4, 0.0, 0.9}, {0.08, 0.06, 0.2}, 0.0};

ArmComponents arm_at(double angle_rad) {
  return {{0, 0, 1}, {0, 1, 0}, {std::cos(angle_rad), std::sin(angle_rad), 0}};
}

Tag tag(const std::string& clip, std::int64_t frame, double angle, double hand, double distance_m,
        double cf = 0.5) {
  Tag t{clip, frame, arm_at(angle), cf, {std::vector<double>(4, hand), std::nullopt}};
  t.context = TagContext{distance_m, 0.0, 0.06};
  return t;
}

std::shared_ptr<const MoveTree> blend_tree(std::vector<Tag> tags, BlendParams b = {}) {
  TreeParams p;
  p.method = MatchMethod::blend;
  p.blend = b;
  auto t = MoveTree::build(std::move(tags), p);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::make_shared<const MoveTree>(std::move(t.value()));
}

TEST(TagContext, DistanceToTheGrownBoxAndTheApproachSpeedWithItsSign) {
  ObjectBox box = kBox;
  box.margin_m = 0.01;
  // 0.3 m above the box's top face (z = 1.0), grown by 0.01: 0.29 m; the next frame 10 ms later 5 mm closer.
  const TagContext c = context_between({0.4, 0.0, 1.3}, {0.4, 0.0, 1.295}, kFrameNs, box);
  EXPECT_NEAR(c.distance_m, 0.29, 1e-12);
  EXPECT_NEAR(c.approach_mps, -0.5, 1e-9);  // closing in: negative
  EXPECT_NEAR(c.object_size_m, 0.06, 1e-12);  // the smallest edge of the plain box
  // Live: the other frame is the previous one (dt < 0); the same motion gives the same approach.
  const TagContext live = context_between({0.4, 0.0, 1.295}, {0.4, 0.0, 1.3}, -kFrameNs, box);
  EXPECT_NEAR(live.approach_mps, -0.5, 1e-9);
  EXPECT_EQ(context_between({0.4, 0, 0.9}, {0.4, 0, 0.9}, 0, box).approach_mps, 0.0);
  EXPECT_EQ(context_between({0.4, 0, 0.9}, {0.4, 0, 0.9}, 0, box).distance_m, 0.0);  // inside: 0
}

TEST(TagContext, TheTaggerGivesEveryTagItsContextWhenTheObjectIsKnown) {
  ClipFrames clip{"c", {}};
  for (int i = 0; i < 4; ++i) {
    ClipFrame f;
    f.t_ns = i * kFrameNs;
    f.arm = {{0, 0, 1.4}, {0.1, 0, 1.2}, {0.4, 0.0, 1.3 - 0.01 * i}};
    f.hand.angles_rad = {0.0};
    clip.frames.push_back(f);
  }
  const std::vector<Tag> tagged = tag_clip(clip, 1, &kBox);
  ASSERT_EQ(tagged.size(), 3u);
  for (const Tag& t : tagged) {
    ASSERT_TRUE(t.context.has_value());
    EXPECT_NEAR(t.context->approach_mps, -1.0, 1e-9);
  }
  EXPECT_NEAR(tagged[1].context->distance_m, 0.29, 1e-12);
  EXPECT_FALSE(tag_clip(clip, 1).front().context.has_value());
}

TEST(TagInterchange, ContextRoundTripsAndItsErrorsNameTheField) {
  Tag t = tag("S01-a00-t01", 10, 0.3, 0.2, 0.12);
  t.context->approach_mps = -0.4;
  auto back = parse_tag_line(format_tag_line(t));
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(*back, t);
  auto bad = parse_tag_line(R"({"clip":"a","frame":0,"arm":{"velocity":[1,0,0],"pole":[0,1,0],"forearm":[0,0,1]},)"
                            R"("cf":0.5,"hand":[0.1],"context":{"distance":-1,"approach":0,"object_size":0.05}})");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("context.distance"), std::string::npos) << bad.error().message;
  auto missing = parse_tag_line(R"({"clip":"a","frame":0,"arm":{"velocity":[1,0,0],"pole":[0,1,0],)"
                                R"("forearm":[0,0,1]},"cf":0.5,"hand":[0.1],"context":{"distance":0.1}})");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("context.approach"), std::string::npos) << missing.error().message;
}

TEST(MoveTreeNearestK, EqualsTheKNearestByBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Tag> tags;
  for (int i = 0; i < 3000; ++i) {
    Tag t{"c" + std::to_string(i % 37), i, {{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}},
          (u(rng) + 1) / 2, {{0.0}, std::nullopt}};
    tags.push_back(t);
  }
  auto built = MoveTree::build(tags);
  ASSERT_TRUE(built.ok());
  const MoveTree& tree = *built;
  std::vector<MoveTree::Neighbour> got;
  for (int q = 0; q < 50; ++q) {
    const ArmFeature f = tree.feature_of({{u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}});
    tree.nearest_k(f, 16, got);
    std::vector<double> all;
    for (std::uint32_t i = 0; i < tree.size(); ++i) all.push_back(std::sqrt(feature_distance_sq(f.data(), tree.feature(i))));
    std::sort(all.begin(), all.end());
    ASSERT_EQ(got.size(), 16u);
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_DOUBLE_EQ(got[i].distance, all[i]) << "query " << q << " rank " << i;
  }
  tree.nearest_k(tree.feature_of(arm_at(0)), 5000, got);
  EXPECT_EQ(got.size(), tree.size());
}

TEST(BlendMethod, ServesTheWeightedMeanOfTheBestScoringTags) {
  // Same arm everywhere; the context tells them apart: two tags recorded near the object (hands 1 and 3) and one
  // far away (hand 10). A query near the object blends the two near ones, each weighted 1 / (score + softening).
  BlendParams b;
  b.neighbours = 2;
  auto tree = blend_tree({tag("A", 0, 0.0, 1.0, 0.02), tag("B", 0, 0.0, 3.0, 0.04), tag("C", 0, 0.0, 10.0, 0.5)}, b);
  LiveMatcher live(tree, LiveParams{});
  // The wrist 0.03 m from the box (above its top face at z = 1.0): 0.01 m from both near tags' distances.
  const Prediction p = live.update({arm_at(0.0), {0.4, 0.0, 1.03}, kBox, 0});
  ASSERT_TRUE(p.valid) << p.error;
  EXPECT_EQ(p.method, MatchMethod::blend);
  EXPECT_EQ(p.blended_tags, 2u);
  const double s = 0.01 / b.distance_scale_m;  // each near tag's score: its distance difference over the scale
  const double w = 1.0 / (s + b.softening);
  EXPECT_NEAR(p.handshape.angles_rad[0], (w * 1.0 + w * 3.0) / (2 * w), 1e-9);
  EXPECT_NEAR(p.cf, 0.5, 1e-12);
  EXPECT_TRUE(p.clip == "A" || p.clip == "B") << p.clip;  // the best-scoring of the two
  // Far away, the far tag dominates.
  LiveMatcher far(tree, LiveParams{});
  EXPECT_GT(far.update({arm_at(0.0), {0.4, 0.0, 1.5}, kBox, 0}).handshape.angles_rad[0], 5.0);
}

TEST(BlendMethod, FollowsTheChosenClipForwardInsteadOfJumping) {
  // Clip A: frames 0..9 along a sweep of the forearm; clip B the same sweep offset by half a step, so B is always a
  // little nearer to a query on B's grid. Without following, the choice would jump between A and B.
  std::vector<Tag> tags;
  for (int i = 0; i < 10; ++i) {
    tags.push_back(tag("A", i * 10, 0.1 * i, 1.0, 0.3));
    tags.push_back(tag("B", i * 10, 0.1 * i + 0.05, 2.0, 0.3));
  }
  BlendParams b;
  b.neighbours = 1;
  auto tree = blend_tree(tags, b);
  LiveMatcher live(tree, LiveParams{});
  int clip_changes = 0;
  std::string last;
  std::int64_t last_frame = -1;
  for (int i = 0; i < 90; ++i) {
    const Prediction p = live.update({arm_at(0.01 * i), {0.4, 0.0, 1.3}, kBox, i * kFrameNs});
    ASSERT_TRUE(p.valid);
    if (!last.empty() && p.clip != last) ++clip_changes;
    if (p.clip == last) {
      EXPECT_GE(p.frame, last_frame);  // forward only
    }
    last = p.clip;
    last_frame = p.frame;
  }
  EXPECT_EQ(clip_changes, 0);
  EXPECT_GE(last_frame, 70);  // it moved along its clip

  b.follow_margin = 0.0;  // no following: the nearer clip every time
  auto jumpy = blend_tree(tags, b);
  LiveMatcher nofollow(jumpy, LiveParams{});
  clip_changes = 0;
  last.clear();
  for (int i = 0; i < 90; ++i) {
    const Prediction p = nofollow.update({arm_at(0.01 * i), {0.4, 0.0, 1.3}, kBox, i * kFrameNs});
    if (!last.empty() && p.clip != last) ++clip_changes;
    last = p.clip;
  }
  EXPECT_GT(clip_changes, 5);
}

TEST(BlendMethod, ATreeWithoutContextServesThePapersMethod) {
  Tag t = tag("A", 0, 0.0, 1.0, 0.1);
  t.context.reset();
  auto built = MoveTree::build({t});
  ASSERT_TRUE(built.ok());
  EXPECT_FALSE(built->has_context());
  auto tree = std::make_shared<const MoveTree>(std::move(*built));
  LiveParams lp;
  lp.method = MatchMethod::blend;
  LiveMatcher live(tree, lp);
  EXPECT_EQ(live.update({arm_at(0.0), {0.4, 0.0, 1.3}, kBox, 0}).method, MatchMethod::paper);
  TreeParams p;
  p.method = MatchMethod::blend;
  auto refused = MoveTree::build({t}, p);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("context"), std::string::npos);
}

TEST(TreeFileFormat2, RecordsTheMethodItsParametersTheContextAndTheClipOrder) {
  BlendParams b;
  b.neighbours = 3;
  b.distance_scale_m = 0.07;
  b.follow_margin = 0.4;
  std::vector<Tag> tags;
  for (int i = 0; i < 6; ++i) tags.push_back(tag(i % 2 ? "B" : "A", i, 0.2 * i, i, 0.05 * i, 0.1 * (6 - i)));
  auto tree = blend_tree(tags, b);
  const std::string path = (std::filesystem::temp_directory_path() / "graspd-blend-format2.gmt").string();
  ASSERT_TRUE(tree->save(path).ok());
  auto loaded = MoveTree::load(path, Verify::full);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->format_version(), 2u);
  EXPECT_EQ(loaded->params().method, MatchMethod::blend);
  EXPECT_EQ(loaded->params().blend, b);
  ASSERT_TRUE(loaded->has_context());
  for (std::uint32_t i = 0; i < loaded->size(); ++i) {
    auto t = loaded->tag(i);
    ASSERT_TRUE(t.ok());
    const auto& want = *std::find_if(tags.begin(), tags.end(), [&](const Tag& x) { return x.clip == t->clip && x.frame == t->frame; });
    EXPECT_EQ(t->context, want.context);
    // The clip order: the next tag of a clip is its next frame.
    if (auto next = loaded->next_in_clip(i)) {
      EXPECT_EQ(loaded->clip(*next), t->clip);
      EXPECT_EQ(loaded->frame(*next), t->frame + 2);
    } else {
      EXPECT_GE(t->frame, 4);
    }
  }
  std::filesystem::remove(path);
}

TEST(TreeFileFormat2, ATreeOfFormat1StillLoadsAndServesThePapersMethod) {
  // tests/fixtures/matcher/tree_format1.gmt: tags_small.jsonl built by a graspctl that wrote format 1.
  auto t = MoveTree::load(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/matcher/tree_format1.gmt", Verify::full);
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(t->format_version(), 1u);
  EXPECT_EQ(t->params().method, MatchMethod::paper);
  EXPECT_FALSE(t->has_context());
  EXPECT_EQ(t->size(), 4u);
  EXPECT_FALSE(t->next_in_clip(0).has_value());
  // The same answers as a tree built now from the same tags.
  auto tags = read_tags_file(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/matcher/tags_small.jsonl");
  ASSERT_TRUE(tags.ok());
  auto fresh = MoveTree::build(*tags);
  ASSERT_TRUE(fresh.ok());
  for (double angle : {0.0, 0.7, 1.6, 3.0}) {
    const ArmFeature f = t->feature_of(arm_at(angle));
    for (Zone z : {Zone::far, Zone::near, Zone::inside}) {
      const MatchAnswer a = t->match(f, z, 0.6), b2 = fresh->match(f, z, 0.6);
      EXPECT_EQ(t->clip(a.tag), fresh->clip(b2.tag));
      EXPECT_EQ(t->frame(a.tag), fresh->frame(b2.tag));
      EXPECT_DOUBLE_EQ(a.distance, b2.distance);
    }
  }
}

TEST(TreeFileFormat2, ABadClipOrderIsRefusedNamingTheOffset) {
  std::vector<Tag> tags;
  for (int i = 0; i < 4; ++i) tags.push_back(tag("A", i, 0.3 * i, i, 0.1));
  auto tree = blend_tree(tags);
  std::vector<std::byte> bytes(tree->bytes().begin(), tree->bytes().end());
  // The clip order section is the last one: swap its first two entries, then fix nothing (its checksum fails).
  const std::size_t end = bytes.size();
  std::swap(bytes[end - 16], bytes[end - 12]);
  auto bad = MoveTree::from_bytes(bytes, "swapped");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("swapped: offset"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace graspd::matcher
