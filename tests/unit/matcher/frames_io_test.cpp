// Frames interchange: lines round-trip, positions or arm components, cf from the spreads, and errors that name
// the line and the field; sequences are consecutive lines in time order; the file is written atomically.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "matcher/frames_io.hpp"

namespace graspd::matcher {
namespace {

FrameRecord sample_frame(const std::string& seq, double t_s) {
  FrameRecord f;
  f.sequence = seq;
  f.subject = "S01";
  f.object_name = "mug";
  f.object = {{0.4, 0.1, 0.9}, {0.08, 0.08, 0.12}, 0.02};
  f.t_ns = static_cast<core::Nanos>(t_s * 1e9);
  f.positions = ArmPositions{{0.0, 0.0, 1.4}, {0.05, -0.1, 1.15}, {0.2, -0.3, 1.0 + t_s}};
  f.effector_m = f.positions->wrist_m;
  f.hand_rad = {0.1, -0.25, 1.5};
  std::array<core::Vec3, kKeypoints> k;
  for (int i = 0; i < kKeypoints; ++i) k[i] = {0.01 * i, 0.02 * i + t_s, 0.9};
  f.keypoints_m = k;
  f.cf = 0.375;
  return f;
}

std::string with(std::string line, const std::string& from, const std::string& to) {
  const auto at = line.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return line.replace(at, from.size(), to);
}

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  auto r = read_frames(in, "f.jsonl");
  return r ? std::string("(no error)") : r.error().message;
}

TEST(FramesIo, ALineRoundTripsEveryField) {
  const FrameRecord f = sample_frame("S01-r01", 1.25);
  const std::string line = format_frame_line(f);
  auto back = parse_frame_line(line);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->sequence, "S01-r01");
  EXPECT_EQ(back->object_name, "mug");
  EXPECT_EQ(back->object.size_m, f.object.size_m);
  EXPECT_EQ(back->object.margin_m, 0.02);
  EXPECT_EQ(back->t_ns, f.t_ns);
  ASSERT_TRUE(back->positions);
  EXPECT_EQ(back->positions->elbow_m, f.positions->elbow_m);
  EXPECT_EQ(back->effector_m, f.positions->wrist_m);
  EXPECT_EQ(back->hand_rad, f.hand_rad);
  EXPECT_EQ(back->keypoints_m, f.keypoints_m);
  EXPECT_EQ(back->cf, 0.375);
  EXPECT_FALSE(back->components);
  EXPECT_EQ(line.find("\"effector\""), std::string::npos) << "the wrist is the default effector: " << line;
}

TEST(FramesIo, ArmComponentsStandInForPositionsAndThenNeedAnEffector) {
  FrameRecord f = sample_frame("s", 0.0);
  f.positions.reset();
  f.components = ArmComponents{{0.01, 0, 0}, {0, 0.1, 0}, {0, 0, -0.25}};
  f.effector_m = {0.3, 0.2, 1.0};
  auto back = parse_frame_line(format_frame_line(f));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_FALSE(back->positions);
  EXPECT_EQ(back->components, f.components);
  EXPECT_EQ(back->effector_m, f.effector_m);
  const std::string no_effector = with(format_frame_line(f), ",\"effector\":[0.3,0.2,1.0]", "");
  auto r = parse_frame_line(no_effector);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("field \"effector\""), std::string::npos) << r.error().message;
}

TEST(FramesIo, CfComesFromTheKeypointsAndTheSubjectsSpreadsWhenNotGiven) {
  FrameRecord f = sample_frame("s", 0.0);
  std::array<core::Vec3, kKeypoints> k{};
  for (int i = 0; i < 5; ++i) k[i] = {0.1, 0.0, 0.0};  // every fingertip 0.1 m from the palm centroid (the origin)
  k[5] = {0.01, 0, 0}, k[6] = {-0.01, 0, 0}, k[7] = {0, 0, 0};
  f.keypoints_m = k;
  const std::string line = with(format_frame_line(f), ",\"cf\":0.375", ",\"spread\":{\"flat\":0.14,\"fist\":0.06}");
  auto r = parse_frame_line(line);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->cf, (0.1 - 0.06) / (0.14 - 0.06), 1e-12);
  auto missing = parse_frame_line(with(format_frame_line(f), ",\"cf\":0.375", ""));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("field \"cf\": missing"), std::string::npos) << missing.error().message;
}

TEST(FramesIo, ErrorsNameTheLineAndTheField) {
  const std::string good = format_frame_line(sample_frame("a", 0.0)) + "\n";
  const std::string second = format_frame_line(sample_frame("a", 0.01));
  EXPECT_NE(error_of(good + "\n" + with(second, "\"wrist\":[0.2", "\"wrist\":[\"x\""))
                .find("f.jsonl line 3: field \"wrist[0]\""),
            std::string::npos);
  EXPECT_NE(error_of(good + with(second, "\"size\":[0.08", "\"size\":[-0.08")).find("line 2: field \"object.size\""),
            std::string::npos);
  EXPECT_NE(error_of(good + with(second, "\"margin\":0.02", "\"margin\":-1")).find("line 2: field \"object.margin\""),
            std::string::npos);
  EXPECT_NE(error_of(good + with(second, "\"hand\":[0.1,", "\"hand\":[")).find("line 2: field \"hand\": 2 angles"),
            std::string::npos);
  EXPECT_NE(error_of(good + "{\"sequence\":").find("line 2: not JSON"), std::string::npos);
  EXPECT_NE(error_of(good + with(second, ",\"elbow\":[0.05,-0.1,1.15]", "")).find("line 2: field \"elbow\": missing"),
            std::string::npos);
}

TEST(FramesIo, ASequenceIsConsecutiveLinesInTimeOrder) {
  const std::string a0 = format_frame_line(sample_frame("a", 0.0)) + "\n";
  const std::string a1 = format_frame_line(sample_frame("a", 0.01)) + "\n";
  const std::string b0 = format_frame_line(sample_frame("b", 0.0)) + "\n";
  EXPECT_NE(error_of(a1 + a0).find("line 2: field \"t\""), std::string::npos);
  EXPECT_NE(error_of(a0 + b0 + a1).find("line 3: field \"sequence\""), std::string::npos);
  EXPECT_NE(error_of(a0 + with(a1, "\"subject\":\"S01\"", "\"subject\":\"S02\"")).find("line 2: field \"subject\""),
            std::string::npos);
  std::istringstream in(a0 + a1 + b0);
  auto seqs = read_frames(in, "f.jsonl");
  ASSERT_TRUE(seqs) << seqs.error().message;
  ASSERT_EQ(seqs->size(), 2u);
  EXPECT_EQ((*seqs)[0].id, "a");
  EXPECT_EQ((*seqs)[0].frames.size(), 2u);
  EXPECT_EQ((*seqs)[1].object_name, "mug");
  EXPECT_EQ((*seqs)[1].object.margin_m, 0.02);
}

TEST(FramesIo, AFileWithJointNamesRoundTripsAtomically) {
  FrameSequence s{"a", "S01", "mug", sample_frame("a", 0).object, {"j0", "j1", "j2"}, {}};
  for (int i = 0; i < 5; ++i) s.frames.push_back(sample_frame("a", 0.01 * i));
  FrameSequence s2 = s;
  s2.id = "b";
  for (FrameRecord& f : s2.frames) f.sequence = "b";
  const std::vector<FrameSequence> seqs{s, s2};
  const std::string path = std::string(GRASPD_BINARY_DIR) + "/frames-io-test-" + std::to_string(::getpid()) + ".jsonl";
  ASSERT_TRUE(write_frames(path, seqs));
  EXPECT_FALSE(std::ifstream(path + ".tmp")) << "the temporary name is gone after the rename";
  auto back = read_frames(path);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((*back)[1].joint_names, s.joint_names);
  EXPECT_EQ(format_frames(*back), format_frames(seqs));
  std::ofstream(path, std::ios::app) << with(format_frame_line(sample_frame("c", 0), s.joint_names), "\"j1\"", "\"jX\"")
                                     << "\n";
  auto bad = read_frames(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find(path + " line 11: field \"joints\""), std::string::npos) << bad.error().message;
  std::remove(path.c_str());
  EXPECT_FALSE(write_frames("/nonexistent-dir/x.jsonl", seqs));
}

}  // namespace
}  // namespace graspd::matcher
