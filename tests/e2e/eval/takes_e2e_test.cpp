// `graspctl tree build` and `graspctl eval` on session folders as a lab records them: a redo supersedes the take it
// redoes, two sessions of one subject with two objects, every take of a trial held out together, a folder copied
// twice, the same directory handling for both commands, and eval's checks before it runs. The sessions are made
// from bundled clips (data/sessions.tar.gz) with the headers a recorded session writes (trial id, take, session,
// object) and a session.json (recorder/CLIP_FORMAT.md).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/session_manifest.hpp"
#include "tests/support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using graspd::testing::run_command;

const std::string kGraspctl = GRASPCTL_PATH;

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// One take to write: the frames of a bundled clip under the header a session gives the take.
struct Take {
  std::string source;  // bundled clip stem, e.g. P01-a00-t01
  std::string name;    // the take's file stem (`<trial>` or `<trial>-r2`)
  std::string trial;   // the header's trial id
  std::string status = "complete";  // the manifest's status when this take is the trial's latest
};

struct Session {
  std::string id, object;
  std::vector<Take> takes;  // recording order: a later take of a trial is the manifest's clip for it
};

class Takes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::string(GRASPD_BINARY_DIR) + "/takes-e2e-" + std::to_string(::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_ + "/bundled");
    const std::string archive = std::string(GRASPD_SOURCE_DIR) + "/data/sessions.tar.gz";
    auto r = run_command("tar -xzf " + archive + " -C " + dir_ + "/bundled --strip-components=2 " +
                         "'sessions/P01/P01-a00-t01.clip' 'sessions/P01/P01-a00-t02.clip' " +
                         "'sessions/P01/P01-a90-t01.clip' 'sessions/P01/P01-a90-t02.clip' 2>&1");
    ASSERT_EQ(r.status, 0) << r.out;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // DIR/<folder>/: each take's clip and a session.json listing each trial's latest take.
  static void write_session(const std::string& folder, const Session& s) {
    const fs::path out = fs::path(dir_) / folder;
    fs::create_directories(out);
    graspd::recorder::SessionManifest m;
    m.session_id = s.id;
    m.subject_id = "P01";
    m.object_name = s.object;
    for (const Take& t : s.takes) {
      graspd::v1::ClipHeader header;
      std::vector<graspd::v1::ClipFrame> frames;
      graspd::recorder::ScanVisitors visit;
      visit.on_frame = [&frames](const graspd::v1::ClipFrame& f, std::uint64_t) { frames.push_back(f); };
      const auto bytes = read_bytes(fs::path(dir_) / "bundled" / (t.source + ".clip"));
      const auto scan = graspd::recorder::scan_clip(bytes, visit);
      ASSERT_TRUE(scan.header) << t.source;
      header = *scan.header;
      header.set_session_id(s.id);
      header.set_object_name(s.object);
      header.set_trial_id(t.trial);
      header.set_clip_name(t.name);
      auto w = graspd::recorder::ClipWriter::open(graspd::recorder::PosixFileSystem::instance(), out.string(), t.name,
                                                  header, 0);
      ASSERT_TRUE(w) << w.error().message;
      for (const auto& f : frames) ASSERT_TRUE((*w)->append_frame(f, f.t_ns()));
      ASSERT_TRUE((*w)->finish(graspd::v1::CLIP_STATUS_COMPLETE, "", frames.back().t_ns()));
      graspd::recorder::ManifestTrial mt;
      mt.trial_id = t.trial;
      mt.clip = t.name + ".clip";
      mt.status = t.status;
      mt.frames = frames.size();
      m.upsert(mt);
    }
    ASSERT_TRUE(graspd::recorder::save_manifest(graspd::recorder::PosixFileSystem::instance(), out.string(), m));
  }

  static std::string dir_;
};
std::string Takes::dir_;

struct Outcome {
  int rc;
  std::string out;  // stdout and stderr
};

Outcome graspctl(const std::string& args) {
  auto r = run_command(kGraspctl + " " + args + " 2>&1");
  return {r.exit_code(), r.out};
}

std::string line_starting(const std::string& text, const std::string& prefix) {
  const auto at = text.find("\n" + prefix);
  if (at == std::string::npos) return text.rfind(prefix, 0) == 0 ? text.substr(0, text.find('\n')) : "";
  return text.substr(at + 1, text.find('\n', at + 1) - at - 1);
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json::object();
}

// Tags a bundled clip gives at interval 10 (every 10th frame with a next frame; the sim clips have no stale frame).
std::size_t tags_of(const std::string& dir, const std::string& stem) {
  std::size_t frames = 0;
  graspd::recorder::ScanVisitors visit;
  visit.on_frame = [&frames](const graspd::v1::ClipFrame&, std::uint64_t) { ++frames; };
  graspd::recorder::scan_clip(read_bytes(fs::path(dir) / "bundled" / (stem + ".clip")), visit);
  return frames == 0 ? 0 : (frames - 2) / 10 + 1;
}

const Session kRedo{"P01-cup-1", "cup",
                    {{"P01-a00-t01", "P01-a00-t01", "P01-a00-t01"},
                     {"P01-a90-t01", "P01-a90-t01", "P01-a90-t01"},
                     {"P01-a00-t02", "P01-a00-t01-r2", "P01-a00-t01"}}};

TEST_F(Takes, TreeBuildUsesTheRedoTakeOnlyAndSaysItSkippedTheOriginal) {
  write_session("redo", kRedo);
  Session only = kRedo;
  only.takes.erase(only.takes.begin());  // the same session without the superseded take
  write_session("redo-only", only);
  const Outcome both = graspctl("tree build " + dir_ + "/redo -o " + dir_ + "/redo.gmt");
  ASSERT_EQ(both.rc, 0) << both.out;
  EXPECT_NE(both.out.find("skipped 1 superseded take"), std::string::npos) << both.out;
  const Outcome alone = graspctl("tree build " + dir_ + "/redo-only -o " + dir_ + "/redo-only.gmt");
  ASSERT_EQ(alone.rc, 0) << alone.out;
  const Outcome a = graspctl("tree info " + dir_ + "/redo.gmt");
  const Outcome b = graspctl("tree info " + dir_ + "/redo-only.gmt");
  ASSERT_EQ(a.rc, 0) << a.out;
  EXPECT_NE(line_starting(a.out, "tags ").find("clips 2,"), std::string::npos) << a.out;
  EXPECT_EQ(line_starting(a.out, "version "), line_starting(b.out, "version "))
      << "the same tags as without the original";
  // --takes all reads every take: 3 clips, the original under its own name.
  const Outcome all = graspctl("tree build " + dir_ + "/redo --takes all -o " + dir_ + "/redo-all.gmt");
  ASSERT_EQ(all.rc, 0) << all.out;
  EXPECT_NE(line_starting(graspctl("tree info " + dir_ + "/redo-all.gmt").out, "tags ").find("clips 3,"),
            std::string::npos);
}

TEST_F(Takes, AnIncompleteFinalTakeIsNotTrainingData) {
  Session s = kRedo;
  s.takes.push_back({"P01-a90-t02", "P01-a90-t02", "P01-a90-t02", "incomplete"});
  write_session("incomplete", s);
  const std::string json = dir_ + "/incomplete.json";
  const Outcome r = graspctl("eval --clips " + dir_ + "/incomplete --holdout trial --json " + json);
  ASSERT_EQ(r.rc, 0) << r.out;
  const nlohmann::json j = read_json(json);
  EXPECT_EQ(j["clips"], 2);
  EXPECT_EQ(j["takes"]["superseded_skipped"], 1);
  EXPECT_EQ(j["takes"]["not_final_skipped"], 1);
  EXPECT_NE(r.out.find("skipped 1 superseded take"), std::string::npos) << r.out;
}

TEST_F(Takes, TrialHoldoutNeverTrainsOnAnotherTakeOfTheHeldOutTrial) {
  Session s = kRedo;
  s.takes.push_back({"P01-a90-t02", "P01-a90-t02", "P01-a90-t02"});
  write_session("all-takes", s);
  const std::string json = dir_ + "/all-takes.json";
  const Outcome r = graspctl("eval --clips " + dir_ + "/all-takes --takes all --holdout trial --json " + json);
  ASSERT_EQ(r.rc, 0) << r.out;
  const nlohmann::json j = read_json(json);
  ASSERT_EQ(j["stale_frames"], 0);
  EXPECT_EQ(j["clips"], 4);
  EXPECT_EQ(j["takes"]["trials"], 3);
  ASSERT_EQ(j["folds"], 3) << "one fold a trial: the original and the redo of a00-t01 held out together";
  // Each fold trains on the clips of the other trials only.
  const double t01 = static_cast<double>(tags_of(dir_, "P01-a00-t01") + tags_of(dir_, "P01-a00-t02"));
  const double a1 = static_cast<double>(tags_of(dir_, "P01-a90-t01"));
  const double a2 = static_cast<double>(tags_of(dir_, "P01-a90-t02"));
  EXPECT_DOUBLE_EQ(j["training_tags_mean"].get<double>(), ((a1 + a2) + (t01 + a2) + (t01 + a1)) / 3.0);
}

TEST_F(Takes, TwoSessionsOfOneSubjectWithTwoObjectsBuildAndEval) {
  write_session("lab/P01-box", {"P01-box-1", "box", {{"P01-a00-t01", "P01-a00-t01", "P01-a00-t01"},
                                                      {"P01-a90-t01", "P01-a90-t01", "P01-a90-t01"}}});
  write_session("lab/P01-mug", {"P01-mug-1", "mug", {{"P01-a00-t02", "P01-a00-t01", "P01-a00-t01"},
                                                      {"P01-a90-t02", "P01-a90-t01", "P01-a90-t01"}}});
  const Outcome build = graspctl("tree build " + dir_ + "/lab -o " + dir_ + "/lab.gmt");
  ASSERT_EQ(build.rc, 0) << build.out;
  EXPECT_NE(line_starting(graspctl("tree info " + dir_ + "/lab.gmt").out, "tags ").find("clips 4,"), std::string::npos);
  const std::string json = dir_ + "/lab.json";
  const Outcome eval = graspctl("eval --clips " + dir_ + "/lab --holdout trial --json " + json);
  ASSERT_EQ(eval.rc, 0) << eval.out;
  const nlohmann::json j = read_json(json);
  EXPECT_EQ(j["clips"], 4);
  EXPECT_EQ(j["folds"], 4) << "a trial of the box and the same trial id with the mug are two trials";
  EXPECT_EQ(j["objects"].size(), 2u);
}

TEST_F(Takes, AFolderCopiedTwiceIsAnErrorNamingBothFiles) {
  write_session("copied/a", kRedo);
  fs::copy(dir_ + "/copied/a", dir_ + "/copied/b", fs::copy_options::recursive);
  const std::string first = dir_ + "/copied/a/P01-a00-t01-r2.clip", second = dir_ + "/copied/b/P01-a00-t01-r2.clip";
  for (const std::string& cmd : {"tree build " + dir_ + "/copied -o " + dir_ + "/copied.gmt",
                                 "eval --clips " + dir_ + "/copied --holdout trial"}) {
    const Outcome r = graspctl(cmd);
    EXPECT_EQ(r.rc, 1) << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find(first), std::string::npos) << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find(second), std::string::npos) << cmd << "\n" << r.out;
  }
}

TEST_F(Takes, TreeBuildAndEvalReadADirectoryTheSameWay) {
  write_session("root/P01-x", kRedo);
  write_session("root/P01-y", {"P01-y-1", "y", {{"P01-a90-t02", "P01-a90-t02", "P01-a90-t02"}}});
  fs::create_directories(dir_ + "/empty/sub");
  // A root of session folders (DIR/*/*.clip) and one session folder (DIR/*.clip): both read by both.
  for (const std::string& d : {dir_ + "/root", dir_ + "/root/P01-x"}) {
    const Outcome build = graspctl("tree build " + d + " -o " + dir_ + "/dirs.gmt");
    EXPECT_EQ(build.rc, 0) << d << "\n" << build.out;
    const std::string json = dir_ + "/dirs.json";
    const Outcome eval = graspctl("eval --clips " + d + " --holdout trial --json " + json);
    EXPECT_EQ(eval.rc, 0) << d << "\n" << eval.out;
    const std::string clips = line_starting(graspctl("tree info " + dir_ + "/dirs.gmt").out, "tags ");
    EXPECT_NE(clips.find("clips " + std::to_string(read_json(json)["clips"].get<int>()) + ","), std::string::npos)
        << d << ": " << clips;
  }
  const Outcome build = graspctl("tree build " + dir_ + "/empty -o " + dir_ + "/empty.gmt");
  const Outcome eval = graspctl("eval --clips " + dir_ + "/empty --holdout trial");
  EXPECT_EQ(build.rc, 1);
  EXPECT_NE(build.out.find("no .clip files in it or in its subfolders"), std::string::npos) << build.out;
  EXPECT_NE(eval.out.find("no .clip files in it or in its subfolders"), std::string::npos) << eval.out;
}

// A flipped byte in a frame chunk of one take: both commands leave that clip out and say which file, at which
// offset and why; a file whose header is bad is an error naming the offset and the reason.
TEST_F(Takes, ADamagedClipIsLeftOutAndNamedWithItsOffset) {
  Session s = kRedo;
  s.takes.push_back({"P01-a90-t02", "P01-a90-t02", "P01-a90-t02"});
  write_session("damaged", s);
  const fs::path victim = fs::path(dir_) / "damaged" / "P01-a90-t01.clip";
  auto bytes = read_bytes(victim);
  std::uint64_t frame_at = 0;
  graspd::recorder::ScanVisitors visit;
  visit.on_frame = [&frame_at](const graspd::v1::ClipFrame&, std::uint64_t offset) {
    if (frame_at == 0) frame_at = offset;
  };
  graspd::recorder::scan_clip(bytes, visit);
  ASSERT_GT(frame_at, 0u);
  bytes[frame_at + 8] ^= 0x20;
  { std::ofstream(victim, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(bytes.data()),
                                                                     static_cast<std::streamsize>(bytes.size())); }
  const std::string where = victim.string() + ": bad chunk at offset " + std::to_string(frame_at);
  const Outcome build = graspctl("tree build " + dir_ + "/damaged -o " + dir_ + "/damaged.gmt");
  ASSERT_EQ(build.rc, 0) << build.out;
  EXPECT_NE(build.out.find("1 damaged clip"), std::string::npos) << build.out;
  EXPECT_NE(build.out.find(where), std::string::npos) << build.out;
  EXPECT_NE(line_starting(graspctl("tree info " + dir_ + "/damaged.gmt").out, "tags ").find("clips 2,"),
            std::string::npos) << "only the two undamaged final takes";
  const std::string json = dir_ + "/damaged.json";
  const Outcome eval = graspctl("eval --clips " + dir_ + "/damaged --holdout trial --json " + json);
  ASSERT_EQ(eval.rc, 0) << eval.out;
  EXPECT_NE(eval.out.find(where), std::string::npos) << eval.out;
  EXPECT_EQ(read_json(json)["takes"]["damaged_skipped"], 1);

  // The header chunk itself bad: not a clip, with where and why.
  auto head = read_bytes(fs::path(dir_) / "damaged" / "P01-a00-t01-r2.clip");
  head[24] ^= 0x01;  // inside the header chunk's payload (the 16-byte preamble, then length and type)
  { std::ofstream(fs::path(dir_) / "damaged" / "P01-a00-t01-r2.clip", std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(head.data()), static_cast<std::streamsize>(head.size())); }
  const Outcome bad = graspctl("tree build " + dir_ + "/damaged -o " + dir_ + "/damaged2.gmt");
  EXPECT_EQ(bad.rc, 1) << bad.out;
  EXPECT_NE(bad.out.find("P01-a00-t01-r2.clip: not a clip: no clip header: offset "), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("CRC32C"), std::string::npos) << bad.out;
}

TEST_F(Takes, EvalRefusesAnObjectMarginForAnObjectNoClipHasBeforeRunning) {
  write_session("margins/P01-box", {"P01-box-2", "box", {{"P01-a00-t01", "P01-a00-t01", "P01-a00-t01"},
                                                         {"P01-a90-t01", "P01-a90-t01", "P01-a90-t01"}}});
  const Outcome r = graspctl("eval --clips " + dir_ + "/margins --holdout trial --object-margin boks=0.02");
  EXPECT_EQ(r.rc, 2) << r.out;
  EXPECT_NE(r.out.find("boks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the clips' objects: 'box'"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("eval " + dir_), std::string::npos) << "no report: " << r.out;
}

TEST_F(Takes, EvalRefusesAnUnwritableJsonPathBeforeRunning) {
  write_session("json/P01-box", {"P01-box-3", "box", {{"P01-a00-t01", "P01-a00-t01", "P01-a00-t01"},
                                                      {"P01-a90-t01", "P01-a90-t01", "P01-a90-t01"}}});
  const Outcome r = graspctl("eval --clips " + dir_ + "/json --holdout trial --json " + dir_ + "/no-such-dir/x.json");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(dir_ + "/no-such-dir/x.json: cannot open for writing"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("eval " + dir_), std::string::npos) << "no report: " << r.out;
  // A path that can be written is left as it was found: no empty file from the check when the run fails.
  const Outcome bad = graspctl("eval --clips " + dir_ + "/json --holdout subject --json " + dir_ + "/left.json");
  EXPECT_NE(bad.rc, 0);
  EXPECT_FALSE(fs::exists(dir_ + "/left.json"));
}

}  // namespace
