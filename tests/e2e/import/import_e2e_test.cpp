// graspctl import as a lab runs it: the dfki-pillow take becomes a frames file that read_frames accepts, with the
// summary on stderr, and so does a BVH hand with finger joints; bad input, and a BVH file without finger joints,
// exit 1 naming the file; --help lists the formats.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "matcher/frames_io.hpp"
#include "tests/support/read_text.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/synthetic_bvh.hpp"

namespace graspd::e2e {
namespace {

struct Outcome {
  int rc = -1;
  std::string out, err;
};

const std::string kFixture = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/dfki-pillow/";

std::string scratch(const std::string& name) {
  return std::string(GRASPD_BINARY_DIR) + "/import-e2e-" + std::to_string(::getpid()) + "-" + name;
}

Outcome graspctl(const std::string& args) {
  const std::string err_path = scratch("stderr");
  const auto c = graspd::testing::run_command(std::string(GRASPCTL_PATH) + " " + args + " 2>" + err_path);
  Outcome r{c.exit_code(), c.out, graspd::testing::read_text(err_path)};
  std::remove(err_path.c_str());
  return r;
}

TEST(ImportQualisys, ThePillowTakeBecomesAFramesFileThatReadsBack) {
  const std::string out = scratch("pillow.jsonl");
  const Outcome r =
      graspctl("import qualisys " + kFixture + "recording.tsv --map " + kFixture + "pillow.toml -o " + out);
  ASSERT_EQ(r.rc, 0) << r.err;
  auto seqs = matcher::read_frames(out);
  ASSERT_TRUE(seqs) << seqs.error().message;
  EXPECT_GE(seqs->size(), 18u);
  EXPECT_LE(seqs->size(), 24u);
  std::size_t frames = 0;
  for (const matcher::FrameSequence& s : *seqs) frames += s.frames.size();
  EXPECT_NE(r.err.find(std::to_string(seqs->size()) + " sequences, " + std::to_string(frames) + " frames written"),
            std::string::npos)
      << "the summary counts what the file holds: " << r.err;
  EXPECT_NE(r.err.find("gaps interpolated"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("dropped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pillow-r01"), std::string::npos) << "each sequence's time range is listed: " << r.err;
  EXPECT_NE(r.err.find("estimated from this take"), std::string::npos) << "cf's source is said: " << r.err;
  EXPECT_EQ((*seqs)[0].joint_names.size(), 10u);
  EXPECT_TRUE(r.out.empty()) << "stdout stays free: " << r.out.substr(0, 200);
  std::remove(out.c_str());
}

TEST(ImportQualisys, BadInputExitsOneNamingTheFileAndWritesNothing) {
  const std::string bad = scratch("bad.tsv");
  std::ofstream(bad) << "NO_OF_FRAMES\t1\nFREQUENCY\t100\nMARKER_NAMES\thand_top\n"
                        "Frame\tTime\thand_top X\thand_top Y\thand_top Z\n1\t0.0\t1\toops\t3\n";
  const std::string out = scratch("never.jsonl");
  Outcome r = graspctl("import qualisys " + bad + " --map " + kFixture + "pillow.toml -o " + out);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("graspctl import qualisys: " + bad + " line 5: column 4 (hand_top Y)"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::ifstream(out)) << "no output on failure";
  r = graspctl("import qualisys " + kFixture + "recording.tsv --map " + bad + " -o " + out);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find(bad), std::string::npos) << "a map that is not TOML is named: " << r.err;
  r = graspctl("import qualisys /nonexistent.tsv --map " + kFixture + "pillow.toml -o " + out);
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("/nonexistent.tsv: cannot open for reading"), std::string::npos) << r.err;
  std::remove(bad.c_str());
}

TEST(ImportBvh, AHandWithFingerJointsBecomesOneSequencePerReach) {
  const std::string bvh = scratch("syn.bvh"), map = scratch("syn.toml"), out = scratch("syn.jsonl");
  std::ofstream(bvh) << graspd::testing::synthetic_bvh(graspd::testing::motion(4));
  std::ofstream(map) << graspd::testing::synthetic_map();
  const Outcome r = graspctl("import bvh " + bvh + " --map " + map + " -o " + out);
  std::remove(bvh.c_str());
  std::remove(map.c_str());
  ASSERT_EQ(r.rc, 0) << r.err;
  auto seqs = matcher::read_frames(out);
  ASSERT_TRUE(seqs) << seqs.error().message;
  ASSERT_EQ(seqs->size(), 4u) << r.err;
  EXPECT_EQ((*seqs)[3].id, "syn-r04");
  EXPECT_EQ((*seqs)[0].joint_names.size(), 15u);
  EXPECT_NE(r.err.find("4 sequences, "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0 frames dropped"), std::string::npos) << "a BVH frame is never missing a joint: " << r.err;
  std::remove(out.c_str());
}

TEST(ImportBvh, AFileWithoutFingerJointsIsRefusedSayingWhichJointsItHas) {
  const std::string map = scratch("cmu.toml");
  std::ofstream(map) << "[take]\nsubject = \"cmu-01\"\n[arm]\nshoulder = \"RightArm\"\nelbow = \"RightForeArm\"\n"
                        "wrist = \"RightHand\"\n[hand]\nthumb = [\"RThumb1\"]\nindex = [\"RIndex1\"]\n"
                        "middle = [\"RMiddle1\"]\nring = [\"RRing1\"]\nlittle = [\"RPinky1\"]\n"
                        "[object]\nname = \"cup\"\ncenter_m = [0, -0.4, 1.0]\nsize_m = [0.1, 0.1, 0.1]\n";
  const std::string out = scratch("cmu.jsonl");
  const Outcome r = graspctl("import bvh /usr/share/assimp/models/BVH/01_01.bvh --map " + map + " -o " + out);
  std::remove(map.c_str());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(
      r.err.find("graspctl import bvh: /usr/share/assimp/models/BVH/01_01.bvh: joint map hand.thumb: \"RThumb1\""),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("RightFingerBase, RThumb"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(out));
}

TEST(ImportHelp, ListsTheFormatsAndTheirOptions) {
  Outcome r = graspctl("import --help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("qualisys"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bvh"), std::string::npos) << r.out;
  r = graspctl("import qualisys --help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("--map"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--output"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace graspd::e2e
