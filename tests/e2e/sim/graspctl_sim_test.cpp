// graspctl's simulated-subject commands as an operator runs them: `emulate subject` prints the two pty paths
// and streams until SIGTERM, and every trial it plays grasps the same object (the subject's default one unless
// told); `sim dataset` writes subject files, verifiable clips and tag lines.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/subject.hpp"
#include "core/time.hpp"
#include "drivers/sim/subject_gen.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/run_command.hpp"

namespace {

std::string run(const std::string& cmd, int* rc) {  // *rc: the wait status
  auto r = graspd::testing::run_command(cmd);
  *rc = r.status;
  return r.out;
}

TEST(GraspctlSim, EmulateSubjectPrintsGloveThenExoPtyAndStopsOnSigterm) {
  const std::string subject = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml";
  graspd::testing::Child emu(GRASPCTL_PATH, {"graspctl", "emulate", "subject", "--subject", subject, "--loop"});
  ASSERT_TRUE(emu.started());
  const std::string text = emu.read_out(2, 10 * graspd::core::kNsPerSec);
  emu.close_out();
  emu.stop(SIGTERM, 10 * graspd::core::kNsPerSec);
  ASSERT_EQ(text.rfind("glove /dev/pts/", 0), 0u) << text;
  EXPECT_NE(text.find("\nexo /dev/pts/"), std::string::npos) << text;
  EXPECT_TRUE(emu.exited_with(0)) << emu.status();
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::size_t at = 0;
  for (std::size_t nl = text.find('\n'); nl != std::string::npos; at = nl + 1, nl = text.find('\n', at)) {
    out.push_back(nlohmann::json::parse(text.substr(at, nl - at), nullptr, false));
  }
  return out;
}

std::vector<double> xyz(const graspd::core::Vec3& v) { return {v.x, v.y, v.z}; }

TEST(GraspctlSim, EmulateSubjectPlaysOneObjectInEveryTrialTheSubjectsDefaultUnlessTold) {
  const std::string subject_file = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml";
  auto subject = graspd::core::load_subject(subject_file);
  ASSERT_TRUE(subject.ok()) << subject.error().message;
  const graspd::drivers::sim::GraspObject expected = graspd::drivers::sim::object_for(*subject);
  int rc = -1;
  const std::string g = GRASPCTL_PATH;
  const auto trials = json_lines(run(g + " emulate subject --subject " + subject_file + " --attempts 2 --list-trials", &rc));
  ASSERT_EQ(rc, 0);
  ASSERT_EQ(trials.size(), 8u);  // 4 angles × 2 attempts
  for (const auto& t : trials) {
    ASSERT_TRUE(t.is_object()) << t.dump();
    EXPECT_EQ(t["object_size_m"].get<std::vector<double>>(), xyz(expected.size_m)) << t.dump();
    EXPECT_EQ(t["object_center_m"].get<std::vector<double>>(), xyz(expected.center_m)) << t.dump();
    EXPECT_EQ(t["object_margin_m"].get<double>(), 0.0) << "the 6 cm box has no grasp margin: " << t.dump();
    EXPECT_GT(t["duration_s"].get<double>(), 1.0) << t.dump();
  }
  EXPECT_EQ(trials[7]["angle_deg"], 90);
  EXPECT_EQ(trials[7]["attempt"], 2);
  const auto told = json_lines(run(g + " emulate subject --subject " + subject_file +
                                       " --object-size 0.025,0.025,0.15 --angle 30 --list-trials", &rc));
  ASSERT_EQ(rc, 0);
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0]["object_size_m"].get<std::vector<double>>(), (std::vector<double>{0.025, 0.025, 0.15}));
  EXPECT_EQ(told[0]["object_margin_m"].get<double>(), 0.10) << "a handle's grasp margin";
  const std::string help = run(g + " emulate subject --help", &rc);
  EXPECT_NE(help.find("default object"), std::string::npos) << help;
}

TEST(GraspctlSim, DatasetWritesSubjectFilesVerifiableClipsAndTagLines) {
  const std::string dir = std::string(GRASPD_BINARY_DIR) + "/sim-dataset-test";
  std::filesystem::remove_all(dir);
  int rc = -1;
  const std::string g = GRASPCTL_PATH;
  const std::string out = run(g + " sim dataset --subjects 2 --attempts 1 --out " + dir + " --seed 5", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("2 subjects, 8 clips"), std::string::npos) << out;
  for (const char* id : {"P01", "P02"}) {
    auto s = graspd::core::load_subject(dir + "/" + id + "/" + id + ".toml");
    ASSERT_TRUE(s.ok()) << s.error().message;
    for (const char* angle : {"00", "30", "60", "90"}) {
      const std::string clip = dir + "/" + id + "/" + id + "-a" + angle + "-t01.clip";
      run(g + " clip verify " + clip, &rc);
      EXPECT_EQ(rc, 0) << clip;
    }
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + id + "/session.json"));
  }
  // P01 takes the handle (grasp margin 0.10 m), P02 the 6 cm box (none): each clip header and manifest says so.
  const std::string handle = run(g + " clip info " + dir + "/P01/P01-a30-t01.clip", &rc);
  EXPECT_NE(handle.find("object: handle-25mm center_m"), std::string::npos) << handle;
  EXPECT_NE(handle.find("margin_m 0.1\n"), std::string::npos) << handle;
  const std::string box = run(g + " clip info " + dir + "/P02/P02-a30-t01.clip", &rc);
  EXPECT_NE(box.find("margin_m 0\n"), std::string::npos) << box;
  const std::string status = run(g + " session status " + dir + "/P01 --json", &rc);
  EXPECT_NE(status.find("\"object_margin_m\":0.1"), std::string::npos) << status;
  std::ifstream tags(dir + "/tags.jsonl");
  std::string line;
  int lines = 0, inside_band = 0, open_hand = 0;
  while (std::getline(tags, line)) {
    ++lines;
    const auto at = line.find("\"cf\":");
    ASSERT_NE(at, std::string::npos) << line;
    const double cf = std::stod(line.substr(at + 5));
    inside_band += cf < 0.1 ? 1 : 0;  // the matcher's inside band
    open_hand += cf > 0.5 ? 1 : 0;
  }
  EXPECT_GT(lines, 8 * 25) << "a tag every 10 frames of ~3 s clips at 100 Hz";
  // The default objects cycle through a thin handle (held in a fist-like power grasp) and wider boxes.
  EXPECT_GE(inside_band, 4) << "holds of the handle";
  EXPECT_GE(open_hand, 8);
  // Deterministic by seed: the same command writes the same tags.
  const std::string again = std::string(GRASPD_BINARY_DIR) + "/sim-dataset-test-2";
  std::filesystem::remove_all(again);
  run(g + " sim dataset --subjects 2 --attempts 1 --out " + again + " --seed 5", &rc);
  ASSERT_EQ(rc, 0);
  std::ifstream a(dir + "/tags.jsonl"), b(again + "/tags.jsonl");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}), std::string(std::istreambuf_iterator<char>(b), {}));
}

}  // namespace
