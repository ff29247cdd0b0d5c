// The method graspd serves, measured on real human grasps as a lab would measure it: the dfki-pillow take
// (tests/fixtures/dfki-pillow, one person reaching for a pillow 21 times, optical mocap) imported with `graspctl
// import qualisys`, a tree built from it with `tree build --frames` (blend by default), and `eval --frames
// --holdout sequence` holding out one reach at a time. The blend method must beat the best baseline (nearest
// neighbour, distance-only, the constant mean hand) by at least 15 % in joint-angle error, change clip at most 3
// times a second and keep the served hand's jerk within 2x the recorded hand's (matcher/PARAMETERS.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kFixture = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/dfki-pillow/";

class RealTake : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::string(GRASPD_BINARY_DIR) + "/real-take-e2e-" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const auto r = graspd::testing::run_command(std::string(GRASPCTL_PATH) + " import qualisys " + kFixture +
                                                "recording.tsv --map " + kFixture + "pillow.toml -o " + frames() + " 2>&1");
    ASSERT_EQ(r.status, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string frames() { return dir_ + "/pillow.jsonl"; }
  static std::string dir_;
};
std::string RealTake::dir_;

TEST_F(RealTake, TreeBuildFromFramesServesTheBlendMethod) {
  const std::string tree = dir_ + "/pillow.gmt";
  auto build = graspd::testing::run_command(std::string(GRASPCTL_PATH) + " tree build --frames " + frames() + " -o " +
                                            tree + " 2>&1");
  ASSERT_EQ(build.status, 0) << build.out;
  auto info = graspd::testing::run_command(std::string(GRASPCTL_PATH) + " tree info " + tree + " 2>&1");
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_NE(info.out.find("format version 2, method blend"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("tags with context"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("clips 21"), std::string::npos) << info.out;
}

TEST_F(RealTake, BlendBeatsEveryBaselineByFifteenPercentWithoutFlickerOrJerk) {
  const std::string json = dir_ + "/eval.json";
  auto r = graspd::testing::run_command(std::string(GRASPCTL_PATH) + " eval --frames " + frames() +
                                        " --holdout sequence --json " + json + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["holdout"], "sequence");
  EXPECT_EQ(j["clips"], 21);
  std::map<std::string, nlohmann::json> by;
  for (const auto& m : j["methods"]) by[m["method"].get<std::string>()] = m["all"];
  const double blend = by["blend"]["joint_angle_deg"].get<double>();
  double best_baseline = 1e9;
  for (const char* b : {"nearest-neighbour", "distance-only", "mean-hand"}) {
    best_baseline = std::min(best_baseline, by[b]["joint_angle_deg"].get<double>());
  }
  EXPECT_LE(blend, 0.85 * best_baseline) << r.out;
  EXPECT_LE(by["blend"]["clip_flicker_per_s"].get<double>(), 3.0) << r.out;
  EXPECT_LE(by["blend"]["jerk_ratio"].get<double>(), 2.0) << r.out;
  EXPECT_GE(blend, by["oracle"]["joint_angle_deg"].get<double>());
  // Fingertips in the palm frame (imported hands have no glove model): the blend's served tags against the recorded.
  EXPECT_LT(by["blend"]["fingertip_mm"].get<double>(), by["nearest-neighbour"]["fingertip_mm"].get<double>());
  EXPECT_LT(by["blend"]["fingertip_mm"].get<double>(), by["mean-hand"]["fingertip_mm"].get<double>());
  EXPECT_TRUE(by["distance-only"]["fingertip_mm"].is_null());
}

}  // namespace
