// `graspctl eval` as a user runs it, on a slice of the bundled sessions (data/sessions.tar.gz: 2 subjects × 2
// angles × 2 attempts): the table has a row per zone and method, the JSON says the same, and the move tree's
// joint-angle error is below the distance-only hand's.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.hpp"

namespace {

namespace fs = std::filesystem;

std::string run(const std::string& cmd, int* rc) {  // *rc: the wait status
  auto r = graspd::testing::run_command(cmd);
  *rc = r.status;
  return r.out;
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string s; std::getline(in, s, sep);) {
    if (!s.empty()) out.push_back(s);
  }
  return out;
}

class GraspctlEval : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One directory a process: ctest runs each case as a process of its own, two at a time under -j2.
    dir_ = std::string(GRASPD_BINARY_DIR) + "/eval-e2e-" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string archive = std::string(GRASPD_SOURCE_DIR) + "/data/sessions.tar.gz";
    int rc = -1;
    const std::string out = run("tar -xzf " + archive + " -C " + dir_ +
                                    " --wildcards 'sessions/P0[12]/P0[12]-a00-t0[12].clip' "
                                    "'sessions/P0[12]/P0[12]-a90-t0[12].clip' 2>&1",
                                &rc);
    ASSERT_EQ(rc, 0) << out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string dir_;
};
std::string GraspctlEval::dir_;

TEST_F(GraspctlEval, PrintsARowPerZoneAndMethodAndWritesTheSameAsJson) {
  int rc = -1;
  const std::string json = dir_ + "/trial.json";
  const std::string out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir_ + "/sessions --holdout trial --json " +
                                  json + " 2>&1",
                              &rc);
  ASSERT_EQ(rc, 0) << out;
  const std::vector<std::string> lines = split(out, '\n');
  // The zone table (2 + 4 zones x 6 methods), the fallback summary (1 + the 3 methods that choose tags), the paths
  // (1 + 3 x 6), the band calls (1 + 2 x 6), the objects (1 + 6 per object: P01 and P02 grasp different objects).
  ASSERT_EQ(lines.size(), 26u + 4u + 19u + 13u + 13u) << out;
  EXPECT_EQ(lines[0].rfind("eval ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("holdout trial, 8 clips of 2 subjects, 8 folds"), std::string::npos) << lines[0];
  EXPECT_EQ(split(lines[1], ' '),
            (std::vector<std::string>{"zone", "method", "frames", "joint-deg", "fingertip-mm", "cf-error", "flicker/s",
                                      "clip-chg/s", "jerk-x"}));
  const std::vector<std::string> zones = {"all", "far", "near", "inside"};
  const std::vector<std::string> methods = {"move-tree", "nearest-neighbour", "distance-only", "blend", "mean-hand",
                                            "oracle"};
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["methods"].size(), methods.size());
  for (std::size_t z = 0; z < zones.size(); ++z) {
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const std::size_t at = 2 + methods.size() * z + m;
      const std::vector<std::string> cells = split(lines[at], ' ');
      ASSERT_EQ(cells.size(), 9u) << lines[at];
      EXPECT_EQ(cells[0], zones[z]);
      EXPECT_EQ(cells[1], methods[m]);
      const nlohmann::json& metrics = z == 0 ? j["methods"][m]["all"] : j["methods"][m]["zones"][zones[z]];
      EXPECT_EQ(j["methods"][m]["method"], methods[m]);
      EXPECT_EQ(std::stoul(cells[2]), metrics["frames"].get<std::size_t>()) << lines[at];
      if (metrics["frames"].get<std::size_t>() > 0) {
        EXPECT_NEAR(std::stod(cells[3]), metrics["joint_angle_deg"].get<double>(), 0.006);
        EXPECT_NEAR(std::stod(cells[4]), metrics["fingertip_mm"].get<double>(), 0.06);
      }
      EXPECT_EQ(cells[6] == "-", metrics["flicker_per_s"].is_null()) << lines[at];
      EXPECT_EQ(cells[7] == "-", metrics["clip_flicker_per_s"].is_null()) << lines[at];
      EXPECT_EQ(cells[8] == "-", metrics["jerk_ratio"].is_null()) << lines[at];
    }
  }
  EXPECT_GT(j["frames"].get<std::size_t>(), 8u * 100u) << "8 clips of some seconds at 100 Hz";
  EXPECT_LT(j["wrist_fit_rms_max_mm"].get<double>(), 0.01) << "the recorded wrist pose is recovered";
  ASSERT_EQ(j["objects"].size(), 2u);
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::size_t by_path = 0, by_object = 0;
    std::size_t by_band = 0;
    for (const auto& [name, metrics] : j["methods"][m]["paths"].items()) by_path += metrics["frames"].get<std::size_t>();
    for (const auto& [name, metrics] : j["methods"][m]["band_calls"].items()) by_band += metrics["frames"].get<std::size_t>();
    EXPECT_EQ(by_band, j["frames"].get<std::size_t>()) << methods[m];
    for (const auto& o : j["objects"]) by_object += o["methods"][methods[m]]["frames"].get<std::size_t>();
    EXPECT_EQ(by_path, j["frames"].get<std::size_t>()) << methods[m];
    EXPECT_EQ(by_object, j["frames"].get<std::size_t>()) << methods[m];
  }
  // The move tree's blended hand is nearer the recorded one than the distance-only hand; the blend method's is nearer
  // than every baseline's; no method passes the oracle.
  auto joint = [&](std::size_t m) { return j["methods"][m]["all"]["joint_angle_deg"].get<double>(); };
  EXPECT_LT(joint(0), joint(2));
  for (std::size_t baseline : {1u, 2u, 4u}) EXPECT_LT(joint(3), joint(baseline)) << methods[baseline];
  for (std::size_t m = 0; m + 1 < methods.size(); ++m) EXPECT_LE(joint(5), joint(m)) << methods[m];
}

TEST_F(GraspctlEval, SubjectHoldoutHasOneFoldASubject) {
  int rc = -1;
  const std::string out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir_ + "/sessions --holdout subject 2>&1", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("holdout subject, 8 clips of 2 subjects, 2 folds"), std::string::npos) << out;
}

// eval takes `tree build`'s parameters with the same names; the report says what it ran with.
nlohmann::json eval_json(const std::string& dir, const std::string& name, const std::string& options) {
  int rc = -1;
  const std::string json = dir + "/" + name + ".json";
  const std::string out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir + "/sessions --holdout subject " +
                                  options + " --json " + json + " 2>&1",
                              &rc);
  EXPECT_EQ(rc, 0) << out;
  std::ifstream in(json);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

TEST_F(GraspctlEval, TakesTheTreeBuildBandsAndTheFarBandDecidesTheFallbacks) {
  // The clips' plain boxes (--box-margin 0: not the handle's recorded margin) leave every frame far; the handle
  // (P01) is held at cf 0, below the far band's cf >= 0.5, so the move tree falls back there. With --far-min=-1
  // the far band holds every tag: no empty-band fallback.
  const nlohmann::json def = eval_json(dir_, "bands-default", "--box-margin 0");
  const nlohmann::json open =
      eval_json(dir_, "bands-open", "--box-margin 0 --far-min=-1 --near-min 0.1 --near-max 0.6 --inside-max 0.2");
  ASSERT_TRUE(def.contains("bands") && open.contains("bands"));
  EXPECT_EQ(def["bands"]["far_min"].get<double>(), 0.5);
  EXPECT_EQ(open["bands"]["far_min"].get<double>(), -1.0);
  EXPECT_EQ(open["bands"]["near_min"].get<double>(), 0.1);
  EXPECT_EQ(open["bands"]["near_max"].get<double>(), 0.6);
  EXPECT_EQ(open["bands"]["inside_max"].get<double>(), 0.2);
  EXPECT_GT(def["methods"][0]["paths"]["cf-band-empty"]["frames"].get<std::size_t>(), 0u);
  EXPECT_EQ(open["methods"][0]["paths"]["cf-band-empty"]["frames"].get<std::size_t>(), 0u);
}

TEST_F(GraspctlEval, TakesTheNearScaleAndTheWeights) {
  // ×100 about the plain box's centre holds every wrist of the slice (the boxes are 2.5 cm and more, the wrists
  // within a metre) and no wrist is in the plain box: every scored frame is near.
  const nlohmann::json j = eval_json(dir_, "near-weights", "--box-margin 0 --near-scale 100 --weights 2,0.5,1");
  ASSERT_TRUE(j.contains("near_scale"));
  EXPECT_EQ(j["near_scale"].get<double>(), 100.0);
  EXPECT_EQ(j["methods"][0]["zones"]["near"]["frames"].get<std::size_t>(), j["frames"].get<std::size_t>());
  EXPECT_EQ(j["weights"], nlohmann::json::parse("[2.0, 0.5, 1.0]"));
  int rc = -1;
  const std::string out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir_ + "/sessions --holdout subject "
                              "--weights 1,2 2>&1", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("--weights"), std::string::npos) << out;
}

const nlohmann::json& object_rows(const nlohmann::json& report, const std::string& object) {
  for (const auto& o : report["objects"]) {
    if (o["object"] == object) return o["methods"];
  }
  static const nlohmann::json none = nlohmann::json::object();
  ADD_FAILURE() << "no rows for object " << object;
  return none;
}

TEST_F(GraspctlEval, AnObjectMarginGrowsOnlyThatObjectsBoxes) {
  // P01 takes the handle, P02 the 6 cm box. A margin for the handle alone gives the handle's clips the matchers'
  // figures of --box-margin 0.10 and the box's clips those of no margin: the zones act through the held-out clip's
  // own box only. (Distance-only's hands come from the training clips' boxes too, so they are not compared.)
  const nlohmann::json per = eval_json(dir_, "object-margin", "--object-margin handle-25mm=0.10");
  const nlohmann::json all = eval_json(dir_, "box-margin", "--box-margin 0.10");
  const nlohmann::json none = eval_json(dir_, "no-margin", "--box-margin 0");
  ASSERT_TRUE(per.contains("object_margins_m"));
  EXPECT_EQ(per["object_margins_m"]["handle-25mm"].get<double>(), 0.10);
  for (const std::string method : {"move-tree", "nearest-neighbour"}) {
    EXPECT_EQ(object_rows(per, "handle-25mm")[method], object_rows(all, "handle-25mm")[method]) << method;
    EXPECT_EQ(object_rows(per, "box-60mm")[method], object_rows(none, "box-60mm")[method]) << method;
  }
  // The margin does change the handle's figures (else the test above proves nothing).
  EXPECT_NE(object_rows(all, "handle-25mm")["move-tree"], object_rows(none, "handle-25mm")["move-tree"]);
  int rc = -1;
  const std::string out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir_ + "/sessions --holdout subject "
                              "--object-margin handle-25mm 2>&1", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("--object-margin: expected NAME=METRES"), std::string::npos) << out;
}

TEST_F(GraspctlEval, EachClipsRecordedMarginIsTheDefault) {
  // The bundled handle clips record the grasp margin 0.10 m, the boxes none (ClipHeader.object_margin_m): eval
  // with no margin option is eval with --object-margin handle-25mm=0.10, JSON for JSON, and not the plain boxes.
  nlohmann::json recorded = eval_json(dir_, "recorded-margin", "");
  nlohmann::json told = eval_json(dir_, "told-margin", "--object-margin handle-25mm=0.10");
  const nlohmann::json plain = eval_json(dir_, "plain-boxes", "--box-margin 0");
  ASSERT_TRUE(recorded.contains("object_margins_m")) << recorded.dump();
  EXPECT_EQ(recorded["object_margins_m"], nlohmann::json::parse(R"({"handle-25mm": 0.1})"));
  recorded.erase("elapsed_s");
  told.erase("elapsed_s");
  EXPECT_EQ(recorded, told);
  EXPECT_TRUE(plain["object_margins_m"].empty()) << plain["object_margins_m"].dump();
  EXPECT_NE(object_rows(recorded, "handle-25mm")["move-tree"], object_rows(plain, "handle-25mm")["move-tree"]);
  EXPECT_EQ(object_rows(recorded, "box-60mm")["move-tree"], object_rows(plain, "box-60mm")["move-tree"]);
}

TEST_F(GraspctlEval, ErrorsNameTheDirectoryAndTheOption) {
  int rc = -1;
  std::string out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir_ + "/nowhere --holdout trial 2>&1", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find(dir_ + "/nowhere: not a directory"), std::string::npos) << out;
  out = run(std::string(GRASPCTL_PATH) + " eval --clips " + dir_ + "/sessions --holdout clip 2>&1", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_NE(out.find("--holdout"), std::string::npos) << out;
}

}  // namespace
