// `graspctl clip replay` as a developer runs it on a simulated session: the offline replay of a `sim dataset`
// clip matches its stored frames; its captures (--capture-out) fuse with `graspctl fuse` to as many frames; and
// --serve plays the clip on ptys to the real CyberGlove and Gypsy drivers, which get every recorded record
// within the clip's duration plus a bound.
#include <gtest/gtest.h>

#include <fstream>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/time.hpp"
#include "drivers/cyberglove/driver.hpp"
#include "drivers/gypsy/driver.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/serial_opener.hpp"

namespace {

namespace fs = std::filesystem;
namespace cg = graspd::drivers::cyberglove;
namespace gy = graspd::drivers::gypsy;
using graspd::core::Nanos;
using graspd::core::kNsPerSec;
using graspd::core::kNsPerMs;
using graspd::testing::Child;

std::string run(const std::string& cmd, int* rc) {  // *rc: the exit code
  auto r = graspd::testing::run_command(cmd);
  *rc = r.exit_code();
  return r.out;
}

// One simulated session (1 subject, 1 attempt per angle), made once for every test here.
class ClipReplayE2e : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("clip_replay_e2e_" + std::to_string(::getpid())));
    int rc = -1;
    run(std::string(GRASPCTL_PATH) + " sim dataset --subjects 1 --attempts 1 --out " + dir_->string() + " 2>&1", &rc);
    ASSERT_EQ(rc, 0);
    for (const auto& e : fs::recursive_directory_iterator(*dir_)) {
      if (e.path().extension() == ".clip" && (clip_ == nullptr || e.path() < *clip_)) {
        delete clip_;
        clip_ = new fs::path(e.path());
      }
      if (e.path().extension() == ".toml") subject_ = new fs::path(e.path());
    }
  }
  static void TearDownTestSuite() {
    if (dir_) fs::remove_all(*dir_);
    delete dir_, delete clip_, delete subject_;
  }
  void SetUp() override {
    ASSERT_NE(clip_, nullptr) << "sim dataset wrote no clip";
    ASSERT_NE(subject_, nullptr) << "sim dataset wrote no subject file";
  }
  static nlohmann::json replay_json(const std::string& extra = "") {
    int rc = -1;
    const std::string out = run(std::string(GRASPCTL_PATH) + " clip replay --json " + clip_->string() + " " + extra, &rc);
    EXPECT_EQ(rc, 0) << out;
    return nlohmann::json::parse(out, nullptr, false);
  }
  static fs::path* dir_;
  static fs::path* clip_;
  static fs::path* subject_;
};
fs::path* ClipReplayE2e::dir_ = nullptr;
fs::path* ClipReplayE2e::clip_ = nullptr;
fs::path* ClipReplayE2e::subject_ = nullptr;

TEST_F(ClipReplayE2e, ASimulatedClipReplaysToItsStoredFrames) {
  int rc = -1;
  const std::string text = run(std::string(GRASPCTL_PATH) + " clip replay " + clip_->string(), &rc);
  EXPECT_EQ(rc, 0) << text;
  EXPECT_NE(text.find("result: match"), std::string::npos) << text;
  const nlohmann::json j = replay_json();
  ASSERT_FALSE(j.is_discarded());
  EXPECT_TRUE(j["compare"]["match"].get<bool>());
  for (const auto& d : j["devices"]) {
    EXPECT_GT(d["records"].get<int>(), 100) << d.dump();
    EXPECT_EQ(d["records"], d["chunks_from_device"]) << d.dump();  // one record a chunk in a sim clip
    EXPECT_EQ(d["bad_records"].get<int>() + d["discarded_bytes"].get<int>(), 0) << d.dump();
  }
  EXPECT_GE(j["compare"]["paired"].get<int>(), j["compare"]["stored"].get<int>() - 6);
  // "re_fused", and its old name "refused" with the same value for the scripts that read it.
  EXPECT_TRUE(j["re_fused"].get<bool>()) << j.dump();
  EXPECT_EQ(j["refused"], j["re_fused"]);
  // The clock fits were warmed from the take (a sim session fuses a warm-up trial first).
  EXPECT_GT(j["clocks"]["cyberglove"]["prior_observations"].get<int>(), 0) << j["clocks"].dump();
  const nlohmann::json cold = replay_json("--cold-clocks");
  EXPECT_EQ(cold["clocks"]["cyberglove"]["prior_observations"], 0) << cold["clocks"].dump();
}

// A clip with a flipped bit in a frame chunk: replay names the bad chunk, reads on after it and exits 1.
TEST_F(ClipReplayE2e, ADamagedClipIsNamedAndDoesNotPass) {
  std::ifstream in(*clip_, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = bytes.size() / 2;
  bytes[at] = static_cast<char>(bytes[at] ^ 0x08);
  const fs::path bad = *dir_ / "damaged.clip";
  std::ofstream(bad, std::ios::binary) << bytes;
  int rc = -1;
  const std::string text = run(std::string(GRASPCTL_PATH) + " clip replay " + bad.string(), &rc);
  EXPECT_EQ(rc, 1) << text;
  EXPECT_NE(text.find("damaged: bad chunk at offset "), std::string::npos) << text;
}

TEST_F(ClipReplayE2e, CapturesOfTheClipFuseToTheSameFrameCount) {
  const fs::path caps = *dir_ / "caps";
  const nlohmann::json j = replay_json("--capture-out " + caps.string());
  ASSERT_FALSE(j.is_discarded());
  const std::string stem = clip_->stem().string();
  const fs::path glove = caps / (stem + ".cyberglove.cap"), exo = caps / (stem + ".gypsy.cap");
  ASSERT_TRUE(fs::exists(glove) && fs::exists(exo));
  int rc = -1;
  const std::string frames = run(std::string(GRASPCTL_PATH) + " fuse --max-delay-ms 40 --subject " +
                                     subject_->string() + " --glove " + glove.string() + " --exo " + exo.string() +
                                     " 2>/dev/null",
                                 &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(static_cast<int>(std::count(frames.begin(), frames.end(), '\n')), j["compare"]["replayed"].get<int>());
}

// The served ptys read by the real drivers, in this process.
struct Served {
  std::atomic<std::uint64_t> glove{0}, exo{0};
  std::atomic<bool> exo_open{false}, done{false};
};

void read_exo(const std::string& path, Served& s) {
  auto driver = gy::Driver::serial(path, graspd::testing::serial_opener(path));
  while (!s.done.load()) {
    driver->poll_once([&](const graspd::core::ExoSample&) { ++s.exo; });
    if (driver->health().state != gy::LinkState::closed) s.exo_open.store(true);
  }
  driver->close();
}

void read_glove(const std::string& path, Served& s, std::string& error) {
  cg::DriverConfig config;
  config.max_reconnect_attempts = 0;  // the served clip ends with a hang-up: stop there
  cg::Driver driver(
      graspd::testing::serial_opener(path),
      config);
  if (auto st = driver.start(); !st) {
    error = st.error().message;
    return;
  }
  while (!s.done.load()) {
    auto r = driver.next_sample(20 * kNsPerMs);
    if (!r) break;  // gone at the end of the recording
    if (r->has_value()) ++s.glove;
  }
}

TEST_F(ClipReplayE2e, ServedPtysGiveTheDriversEveryRecordOfTheClip) {
  const nlohmann::json j = replay_json();
  ASSERT_FALSE(j.is_discarded());
  const int glove_records = j["devices"][0]["records"].get<int>(), exo_frames = j["devices"][1]["records"].get<int>();
  Child serve(GRASPCTL_PATH, {"graspctl", "clip", "replay", clip_->string(), "--serve", "--json"});
  ASSERT_TRUE(serve.started());
  const nlohmann::json paths = nlohmann::json::parse(serve.read_out(1, 10 * kNsPerSec), nullptr, false);
  ASSERT_TRUE(paths.is_object() && paths.contains("glove") && paths.contains("exo")) << paths.dump();
  Served s;
  const Nanos t0 = graspd::core::monotonic_now_ns();
  std::thread exo(read_exo, paths["exo"].get<std::string>(), std::ref(s));
  while (!s.exo_open.load() && graspd::core::monotonic_now_ns() - t0 < 5 * kNsPerSec) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::string glove_error;
  std::thread glove(read_glove, paths["glove"].get<std::string>(), std::ref(s), std::ref(glove_error));
  glove.join();  // ends when the served glove hangs up after the last record
  const double seconds = static_cast<double>(graspd::core::monotonic_now_ns() - t0) / 1e9;
  const bool ended = serve.wait(3 * kNsPerSec);
  // The last exoskeleton frames in flight: up to 2 s on a loaded machine (a fixed 100 ms lost one at ctest -j2).
  const Nanos t1 = graspd::core::monotonic_now_ns();
  while (s.exo.load() < static_cast<std::uint64_t>(exo_frames) &&
         graspd::core::monotonic_now_ns() - t1 < 2 * kNsPerSec) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  s.done.store(true);
  exo.join();
  if (!ended) serve.stop(SIGTERM, 10 * kNsPerSec);
  EXPECT_TRUE(glove_error.empty()) << glove_error;
  EXPECT_TRUE(serve.exited_with(0)) << "wait status " << serve.status();
  EXPECT_EQ(s.glove.load(), static_cast<std::uint64_t>(glove_records));
  EXPECT_EQ(s.exo.load(), static_cast<std::uint64_t>(exo_frames));
  const double clip_s = static_cast<double>(glove_records) / 100.0;  // 100 Hz records
  EXPECT_LT(seconds, clip_s + 3.0) << "served for " << seconds << " s, the clip lasts " << clip_s << " s";
}

TEST_F(ClipReplayE2e, ServingInALoopStopsCleanlyOnSigterm) {
  Child serve(GRASPCTL_PATH, {"graspctl", "clip", "replay", clip_->string(), "--serve", "--loop", "--speed", "4"});
  ASSERT_TRUE(serve.started());
  const std::string text = serve.read_out(1, 10 * kNsPerSec);
  EXPECT_EQ(text.rfind("glove /dev/pts/", 0), 0u) << text;  // `graspctl emulate subject`'s shape
  const bool exited = serve.stop(SIGTERM, 3 * kNsPerSec);
  EXPECT_TRUE(exited) << "still running 3 s after SIGTERM";
  EXPECT_TRUE(serve.exited_with(0)) << "wait status " << serve.status();
}

}  // namespace
