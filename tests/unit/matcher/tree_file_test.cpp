// The interchange formats and the tree file: round trips, answers on a readable fixture, and errors that name
// the line and field (JSON lines) or the file and byte offset (tree file).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"
#include "matcher/tag_io.hpp"

namespace graspd::matcher {
namespace {

const std::string kFixtures = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/matcher/";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("graspd-matcher-test-" + std::to_string(::getpid()) + "-" + name)).string();
}

std::vector<std::byte> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> b(c.size());
  std::memcpy(b.data(), c.data(), c.size());
  return b;
}

void write_all(const std::string& path, const std::vector<std::byte>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST(TagInterchange, FixtureAnswersAreTheOnesTheReadmeWorksOut) {
  auto tags = read_tags_file(kFixtures + "tags_small.jsonl");
  ASSERT_TRUE(tags.ok()) << tags.error().message;
  ASSERT_EQ(tags->size(), 4u);
  EXPECT_TRUE((*tags)[3].hand.keypoints_m.has_value());
  auto tree = MoveTree::build(tags.value());
  ASSERT_TRUE(tree.ok());
  std::ifstream q(kFixtures + "queries_small.jsonl");
  std::vector<AnswerLine> got;
  std::string line;
  std::vector<std::string> first_lines;
  while (std::getline(q, line)) {
    first_lines.push_back(line);
    auto query = parse_query_line(line);
    ASSERT_TRUE(query.ok()) << query.error().message;
    got.push_back(answer_line(tree.value(), tree->match(query.value(), 0.6)));
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].clip, "S01-a00-t01");
  EXPECT_EQ(got[0].frame, 0);
  EXPECT_EQ(got[0].zone, Zone::far);
  EXPECT_FALSE(got[0].fallback);
  EXPECT_NEAR(got[0].distance, 0.0, 1e-15);
  EXPECT_EQ(got[1].frame, 0);
  EXPECT_EQ(got[1].zone, Zone::near);
  EXPECT_TRUE(got[1].fallback);
  const MatchAnswer wide = tree->match(parse_query_line(first_lines[1]).value(), 1.0);
  EXPECT_EQ(tree->frame(wide.tag), 10);
  EXPECT_FALSE(wide.fallback);
  EXPECT_NEAR(wide.distance, std::sqrt(2 - std::sqrt(2.0)), 1e-12);
  EXPECT_EQ(got[2].frame, 20);
  EXPECT_EQ(got[2].zone, Zone::inside);
  EXPECT_EQ(got[2].distance, 0.0);
  EXPECT_EQ(got[3].clip, "S01-a90-t01");
  EXPECT_TRUE(got[3].fallback);
  // The answer line parses back to itself.
  auto back = parse_answer_line(format_answer_line(got[3]));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->clip, got[3].clip);
  EXPECT_EQ(back->fallback, true);
}

TEST(TagInterchange, ErrorsNameTheLineAndTheField) {
  auto tags = read_tags_file(kFixtures + "bad_tags.jsonl");
  ASSERT_FALSE(tags.ok());
  EXPECT_NE(tags.error().message.find("line 2"), std::string::npos) << tags.error().message;
  EXPECT_NE(tags.error().message.find("\"arm.pole\""), std::string::npos) << tags.error().message;
  EXPECT_NE(parse_query_line(R"({"arm":{"velocity":[1,0,0],"pole":[0,1,0],"forearm":[0,0,1]},"effector":[0,0,0]})")
                .error().message.find("\"object\""), std::string::npos);
  EXPECT_NE(parse_tag_line("{\"clip\":3}").error().message.find("\"clip\""), std::string::npos);
  EXPECT_NE(parse_tag_line("{not json").error().message.find("not JSON"), std::string::npos);
}

// Found by fuzz_tags: a number that overflows a double made nlohmann throw out_of_range, which escaped.
TEST(TagInterchange, NumbersThatOverflowADoubleAreAnErrorNotACrash) {
  const auto tag = parse_tag_line(
      R"({"clip":"c","frame":0,"arm":{"velocity":[1,0,0],"pole":[0,1,0],"forearm":[0,0,1]},"cf":1e999,"hand":[0]})");
  ASSERT_FALSE(tag.ok());
  EXPECT_FALSE(tag.error().message.empty());
  EXPECT_FALSE(parse_query_line("6e660").ok());
  std::istringstream in("{\"clip\":\"c\",\"frame\":1e999}\n");
  const auto tags = read_tags(in, "overflow.jsonl");
  ASSERT_FALSE(tags.ok());
  EXPECT_NE(tags.error().message.find("line 1"), std::string::npos) << tags.error().message;
}

TEST(TagInterchange, TagsRoundTripThroughTextAndTheTree) {
  SyntheticParams p;
  p.keypoints = true;
  const std::vector<Tag> tags = synthetic_tags(300, 5, p);
  std::stringstream s;
  write_tags(s, tags);
  auto back = read_tags(s, "memory");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back.value(), tags);  // doubles print with round-trip precision
  auto tree = MoveTree::build(tags);
  ASSERT_TRUE(tree.ok());
  std::vector<Tag> from_tree;
  for (std::uint32_t i = 0; i < tree->size(); ++i) from_tree.push_back(tree->tag(i).value());
  auto key = [](const Tag& a, const Tag& b) { return std::tie(a.clip, a.frame) < std::tie(b.clip, b.frame); };
  std::vector<Tag> sorted = tags;
  std::sort(sorted.begin(), sorted.end(), key);
  std::sort(from_tree.begin(), from_tree.end(), key);
  EXPECT_EQ(from_tree, sorted);
}

TEST(TreeFile, SavesAndLoadsTheSameTreeAndVersion) {
  const std::vector<Tag> tags = synthetic_tags(2000, 3);
  auto tree = MoveTree::build(tags);
  ASSERT_TRUE(tree.ok());
  const std::string path = temp_path("roundtrip.tree");
  ASSERT_TRUE(tree->save(path).ok());
  auto loaded = MoveTree::load(path, Verify::full);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->version(), tree->version());
  EXPECT_EQ(loaded->size(), tree->size());
  EXPECT_EQ(loaded->params(), tree->params());
  for (std::uint32_t i = 0; i < tree->size(); i += 97) EXPECT_EQ(loaded->tag(i).value(), tree->tag(i).value());
  // Same tags in another order build the same tree: the version is a content id.
  std::vector<Tag> shuffled(tags.rbegin(), tags.rend());
  EXPECT_EQ(MoveTree::build(shuffled)->version(), tree->version());
  TreeParams other;
  other.default_threshold = 0.3;
  EXPECT_NE(MoveTree::build(tags, other)->version(), tree->version());
  std::filesystem::remove(path);
}

// A tree of several MiB, so that its bulk sections are hashed in several pread chunks: it loads with the full
// check, and a flipped byte that the structural check lets through (a bulk section) is caught by the full one,
// which names the section and an offset inside it, wherever in the file the byte is.
TEST(TreeFile, TheFullCheckReadsEveryBulkByteOfALargeTree) {
  auto tree = MoveTree::build(synthetic_tags(12000, 5));
  ASSERT_TRUE(tree.ok());
  const std::string path = temp_path("large.tree");
  ASSERT_TRUE(tree->save(path).ok());
  const std::vector<std::byte> good = read_all(path);
  ASSERT_GT(good.size(), std::size_t{3} << 20);
  auto loaded = MoveTree::load(path, Verify::full);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  std::size_t bulk_flips = 0;
  for (std::size_t at = 4096; at < good.size(); at += good.size() / 23) {
    std::vector<std::byte> bad = good;
    bad[at] ^= std::byte{0x10};
    write_all(path, bad);
    if (!MoveTree::load(path, Verify::structure).ok()) continue;  // not a bulk byte: the quick check caught it
    ++bulk_flips;
    auto r = MoveTree::load(path, Verify::full);
    ASSERT_FALSE(r.ok()) << "a flip at " << at << " passed the full check";
    EXPECT_NE(r.error().message.find("checksum mismatch"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("section '"), std::string::npos) << r.error().message;
  }
  EXPECT_GE(bulk_flips, std::size_t{10});  // most of the file is bulk sections
  std::filesystem::remove(path);
}

TEST(TreeFile, TruncatedOrCorruptFilesAreRejectedWithFileAndOffset) {
  auto tree = MoveTree::build(synthetic_tags(500, 4));
  ASSERT_TRUE(tree.ok());
  const std::string path = temp_path("bad.tree");
  ASSERT_TRUE(tree->save(path).ok());
  const std::vector<std::byte> good = read_all(path);
  // Every truncation point fails, naming the file and an offset.
  for (std::size_t cut : {std::size_t{0}, std::size_t{7}, std::size_t{100}, good.size() / 2, good.size() - 1}) {
    write_all(path, std::vector<std::byte>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(cut)));
    auto r = MoveTree::load(path);
    ASSERT_FALSE(r.ok()) << cut;
    EXPECT_NE(r.error().message.find(path), std::string::npos);
    EXPECT_NE(r.error().message.find("offset"), std::string::npos) << r.error().message;
  }
  // A flipped byte anywhere fails a full check; in the index it fails even the quick structural check.
  for (std::size_t at : {std::size_t{3}, std::size_t{9}, std::size_t{60}, std::size_t{200}, good.size() / 3,
                         good.size() - 40}) {
    std::vector<std::byte> bad = good;
    bad[at] ^= std::byte{0x5A};
    write_all(path, bad);
    auto r = MoveTree::load(path, Verify::full);
    ASSERT_FALSE(r.ok()) << at;
    EXPECT_NE(r.error().message.find("offset"), std::string::npos) << r.error().message;
  }
  std::vector<std::byte> bad = good;
  bad[good.size() - 40] ^= std::byte{0x01};
  write_all(path, bad);
  EXPECT_FALSE(MoveTree::load(path, Verify::structure).ok());
  std::filesystem::remove(path);
  auto missing = MoveTree::load(path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("open"), std::string::npos);
}

}  // namespace
}  // namespace graspd::matcher
