// The daemon's tree load checks every section: a tree file with a flipped byte in a bulk section (which the
// quick structural check lets through) is refused naming the file, the section and the offset, and the tree
// loaded before stays in use.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/subject.hpp"
#include "capture/pipeline.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/synthetic.hpp"
#include "tests/support/fixture_subject.hpp"

namespace graspd::capture {
namespace {

namespace fs = std::filesystem;
namespace v1 = graspd::v1;

struct NullSink final : EventSink {
  void publish(const v1::Prediction&) override {}
  void publish(const v1::FusedFrame&) override {}
  void publish(const v1::DeviceStatus&) override {}
  void publish(const v1::SessionEvent&) override {}
};

std::vector<char> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PipelineTreeVerify, ACorruptBulkSectionIsRefusedAndTheLoadedTreeStays) {
  const fs::path dir = fs::temp_directory_path() / ("graspd-tree-verify-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path good = dir / "good.gmt", bad = dir / "bad.gmt";
  auto built = matcher::MoveTree::build(matcher::synthetic_tags(3000, 9));
  ASSERT_TRUE(built.ok()) << built.error().message;
  ASSERT_TRUE(built->save(good.string()).ok());

  // A byte in the middle of the file (the bulk sections take most of it) that the structural check lets through.
  std::vector<char> bytes = read_all(good);
  std::size_t at = bytes.size() / 2;
  for (;; at += 64) {
    ASSERT_LT(at, bytes.size()) << "no bulk byte found";
    bytes[at] = static_cast<char>(bytes[at] ^ 0x08);
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (matcher::MoveTree::load(bad.string(), matcher::Verify::structure).ok()) break;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x08);
  }

  NullSink sink;
  const core::Subject subject = graspd::testing::load_fixture_subject("S01.toml");
  auto p = Pipeline::create(sink, subject);
  ASSERT_TRUE(p.ok()) << p.error().message;
  ASSERT_TRUE((*p)->load_tree(good.string()).ok());
  const std::string version = (*p)->tree_version();

  auto st = (*p)->load_tree(bad.string());
  ASSERT_FALSE(st.ok()) << "a corrupt tree was loaded";
  const std::string& why = st.error().message;
  EXPECT_NE(why.find(bad.string()), std::string::npos) << why;
  EXPECT_NE(why.find("checksum mismatch"), std::string::npos) << why;
  EXPECT_NE(why.find("offset"), std::string::npos) << why;
  EXPECT_EQ((*p)->tree_version(), version);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace graspd::capture
