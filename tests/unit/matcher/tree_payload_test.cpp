// A loaded tree's per-tag payloads (arm components, hand angles, keypoints) are read from the file, not through
// its mapping: the same values as the built tree, the pages stay out of the process, and a file cut short under a
// loaded tree gives an error naming the file, the offset and the tag instead of a SIGBUS.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "matcher/live_matcher.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"

namespace graspd::matcher {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("graspd-payload-test-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

// Resident kB of the mapping of this process that holds `address` (from /proc/self/smaps), or -1.
long resident_kb_of_mapping(const void* address) {
  std::ifstream in("/proc/self/smaps");
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-' && line.find(':') > line.find(' ')) {
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind("Rss:", 0) == 0) return std::stol(line.substr(4));
  }
  return -1;
}

struct SavedTree {
  std::vector<Tag> tags;
  MoveTree built;
  std::string path;
};

SavedTree saved_tree(std::size_t count, const std::string& name) {
  SyntheticParams p;
  p.keypoints = true;
  SavedTree s;
  s.tags = synthetic_tags(count, 11, p);
  auto tree = MoveTree::build(s.tags);
  EXPECT_TRUE(tree.ok()) << tree.error().message;
  s.built = std::move(tree.value());
  s.path = temp_path(name);
  EXPECT_TRUE(s.built.save(s.path).ok());
  return s;
}

TEST(TreePayload, ALoadedTreeReadsTheSameArmsHandsAndKeypointsAsTheBuiltOne) {
  SavedTree s = saved_tree(3000, "same.tree");
  auto loaded = MoveTree::load(s.path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded->size(), s.built.size());
  for (std::uint32_t i = 0; i < loaded->size(); ++i) {
    auto a = loaded->tag(i);
    auto b = s.built.tag(i);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok()) << b.error().message;
    ASSERT_TRUE(a->hand.keypoints_m.has_value());
    ASSERT_EQ(a.value(), b.value()) << "tag " << i;
  }
  std::filesystem::remove(s.path);
}

TEST(TreePayload, ReadingEveryHandshapeLeavesThePayloadPagesOutOfTheProcess) {
  SavedTree s = saved_tree(20000, "resident.tree");
  auto loaded = MoveTree::load(s.path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const std::size_t payload_bytes = loaded->size() * (loaded->hand_angles() + kKeypoints * 3) * sizeof(double);
  const long before_kb = resident_kb_of_mapping(loaded->bytes().data());
  ASSERT_GE(before_kb, 0) << "no mapping holds the tree";
  for (std::uint32_t i = 0; i < loaded->size(); ++i) {
    auto h = loaded->hand(i);
    ASSERT_TRUE(h.ok()) << h.error().message;
    ASSERT_EQ(h->angles_rad, s.built.hand(i)->angles_rad);
  }
  const long after_kb = resident_kb_of_mapping(loaded->bytes().data());
  // Through the mapping, reading every hand and keypoint would make all of their pages resident.
  EXPECT_LT(static_cast<std::size_t>(after_kb - before_kb) * 1024, payload_bytes / 20)
      << "resident " << before_kb << " kB after loading, " << after_kb << " kB after reading every handshape, of a "
      << loaded->bytes().size() / 1024 << " kB file with " << payload_bytes / 1024 << " kB of handshapes";
  std::filesystem::remove(s.path);
}

TEST(TreePayload, AFileCutShortUnderALoadedTreeIsAnErrorNamingTheFileOffsetAndTag) {
  SavedTree s = saved_tree(2000, "cut.tree");
  auto loaded = MoveTree::load(s.path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const std::uint32_t last = static_cast<std::uint32_t>(loaded->size() - 1);
  ASSERT_TRUE(loaded->hand(last).ok());
  // The hand section lies before the keypoints and the index: cut the file in the middle of the hands.
  const auto at_hand_of_first = loaded->bytes().size() / 2;
  std::filesystem::resize_file(s.path, at_hand_of_first);
  auto h = loaded->hand(last);
  ASSERT_FALSE(h.ok());
  const std::string& m = h.error().message;
  EXPECT_NE(m.find(s.path), std::string::npos) << m;
  EXPECT_NE(m.find("offset "), std::string::npos) << m;
  EXPECT_NE(m.find("of tag " + std::to_string(last)), std::string::npos) << m;
  auto t = loaded->tag(last);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find(s.path), std::string::npos) << t.error().message;
  std::filesystem::remove(s.path);
}

}  // namespace
}  // namespace graspd::matcher
