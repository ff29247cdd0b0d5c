// `clip replay --serve` on a clip that holds the glove's start-up exchange (both directions, as a recording
// through RecordingTransport has it): the served glove answers the real driver's commands with the recorded
// answers, not from the emulator, and then streams the recorded records. The clip is written here from the
// CyberGlove replay suite's capture tests/replay/cyberglove/clean_22_ts_status.cap.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/subject.hpp"
#include "core/time.hpp"
#include "drivers/cyberglove/driver.hpp"
#include "drivers/transport/capture.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/serial_opener.hpp"

namespace {

namespace fs = std::filesystem;
namespace cg = graspd::drivers::cyberglove;
namespace tp = graspd::drivers::transport;
using graspd::core::Nanos;
using graspd::core::kNsPerSec;
using graspd::core::kNsPerMs;

constexpr Nanos kT0 = 7'000 * kNsPerSec;

// A glove-only clip whose raw chunks are the capture's chunks, both directions, at their capture times.
std::string write_clip(const fs::path& dir, const tp::Capture& cap) {
  graspd::v1::ClipHeader h;
  h.set_format_version(1);
  h.set_subject_id("S01");
  h.mutable_calibration()->set_glove_sensors(22);
  h.mutable_calibration()->set_hand("right");
  auto* glove = h.add_devices();
  glove->set_device(graspd::v1::CLIP_DEVICE_CYBERGLOVE);
  glove->set_name("cyberglove");
  for (const char* key : {"sensors", "timestamp", "status", "hires"}) {
    if (auto v = cap.header.get(key)) (*glove->mutable_options())[key] = *v;
  }
  h.set_clip_name("handshake");
  graspd::recorder::PosixFileSystem files;
  auto w = graspd::recorder::ClipWriter::open(files, dir.string(), "handshake", h, kT0);
  EXPECT_TRUE(w);
  for (const tp::CaptureChunk& c : cap.chunks) {
    graspd::v1::RawChunk r;
    r.set_device(graspd::v1::CLIP_DEVICE_CYBERGLOVE);
    r.set_direction(c.dir == tp::Direction::to_device ? graspd::v1::RAW_DIRECTION_TO_DEVICE
                                                      : graspd::v1::RAW_DIRECTION_FROM_DEVICE);
    r.set_host_ns(kT0 + c.t_ns);
    r.set_data(std::string(c.bytes.begin(), c.bytes.end()));
    EXPECT_TRUE((*w)->append_raw(r, kT0 + c.t_ns));
  }
  auto done = (*w)->finish(graspd::v1::CLIP_STATUS_COMPLETE, "", kT0 + kNsPerSec);
  EXPECT_TRUE(done);
  return done ? *done : std::string();
}

TEST(ClipReplayServe, AClipWithTheRecordedStartUpAnswersTheDriverFromTheRecording) {
  auto cap = tp::load_capture_or_raw(std::string(GRASPD_SOURCE_DIR) + "/tests/replay/cyberglove/clean_22_ts_status.cap");
  ASSERT_TRUE(cap) << cap.error().message;
  std::size_t records = 0;  // '<' chunks after the last '>' (the capture holds one record a chunk there)
  for (const tp::CaptureChunk& c : cap->chunks) records = c.dir == tp::Direction::to_device ? 0 : records + 1;
  ASSERT_GT(records, 5u);
  const fs::path dir = fs::temp_directory_path() / ("clip_replay_hs_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string clip = write_clip(dir, *cap);
  graspd::testing::Child serve(GRASPCTL_PATH, {"graspctl", "clip", "replay", clip, "--serve", "--json"}, true);
  ASSERT_TRUE(serve.started());
  const nlohmann::json paths = nlohmann::json::parse(serve.read_out(1, 10 * kNsPerSec), nullptr, false);
  ASSERT_TRUE(paths.is_object() && paths.contains("glove")) << paths.dump();
  EXPECT_FALSE(paths.contains("exo"));  // no gypsy chunks: not served
  const std::string port = paths["glove"].get<std::string>();
  cg::DriverConfig config;
  config.max_reconnect_attempts = 0;
  cg::Driver driver(
      graspd::testing::serial_opener(port),
      config);
  const auto started = driver.start();
  if (!started) {
    serve.stop(SIGTERM, 10 * kNsPerSec);
    FAIL() << started.error().message << "\nserve said: " << serve.read_err(0, kNsPerSec);
  }
  std::size_t got = 0;
  const Nanos deadline = graspd::core::monotonic_now_ns() + 5 * kNsPerSec;
  while (graspd::core::monotonic_now_ns() < deadline) {
    auto r = driver.next_sample(20 * kNsPerMs);
    if (!r) break;  // the served glove hung up after the recording
    if (r->has_value()) ++got;
  }
  const std::string log = serve.read_err(0, 5 * kNsPerSec);
  serve.wait(10 * kNsPerSec);  // it ends by itself once the recording has played
  fs::remove_all(dir);
  EXPECT_EQ(got, records);
  EXPECT_EQ(driver.info().format.sensors, 22);
  EXPECT_NE(log.find("start-up recorded"), std::string::npos) << log;
  EXPECT_EQ(log.find("matched no recorded command"), std::string::npos) << log;
  EXPECT_EQ(log.find("never sent the recorded command"), std::string::npos) << log;
  EXPECT_TRUE(serve.exited_with(0)) << "wait status " << serve.status() << "\n" << log;
}

}  // namespace
