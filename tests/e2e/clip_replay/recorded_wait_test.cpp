// Clip replay fuses with the wait for the arm a clip's frames were fused with: ClipHeader.fuse_delay_ns when the
// header has it, else what its recording front end used (graspd: at once; graspctl and `sim dataset`: 40 ms).
// The bundled sessions (data/sessions.tar.gz, headers without the field) still replay frame for frame.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "recorder/clip_replay.hpp"

namespace graspd::recorder {
namespace {

namespace fs = std::filesystem;

v1::ClipHeader header_with_device(bool graspd_option) {
  v1::ClipHeader h;
  auto* d = h.add_devices();
  d->set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  d->set_name("cyberglove");
  d->set_transport("serial");
  if (graspd_option) (*d->mutable_options())["config_name"] = "glove";
  return h;
}

TEST(RecordedFuseDelay, TheHeadersFieldWins) {
  v1::ClipHeader h = header_with_device(true);
  h.set_fuse_delay_ns(25 * core::kNsPerMs);
  EXPECT_EQ(recorded_fuse_delay_ns(h), 25 * core::kNsPerMs);
  h.set_fuse_delay_ns(0);
  EXPECT_EQ(recorded_fuse_delay_ns(h), 0) << "a recorded 0 is a value, not an absent field";
}

TEST(RecordedFuseDelay, WithoutItGraspdsClipsWereFusedAtOnceAndGraspctlsWaited40Ms) {
  EXPECT_EQ(recorded_fuse_delay_ns(header_with_device(true)), 0);
  EXPECT_EQ(recorded_fuse_delay_ns(header_with_device(false)), kRecordedFuseDelayNs);
  EXPECT_EQ(kRecordedFuseDelayNs, 40 * core::kNsPerMs);
}

TEST(RecordedFuseDelay, BundledClipsReplayWithTheWaitTheyWereRecordedWith) {
  const fs::path dir = fs::path(GRASPD_BINARY_DIR) / ("recorded-wait-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cmd = "tar -xzf " + std::string(GRASPD_SOURCE_DIR) + "/data/sessions.tar.gz -C " + dir.string() +
                          " sessions/P01/P01-a00-t01.clip sessions/P03/P03-a60-t02.clip";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* name : {"sessions/P01/P01-a00-t01.clip", "sessions/P03/P03-a60-t02.clip"}) {
    std::ifstream in(dir / name, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(bytes.empty()) << name;
    auto r = replay_clip(bytes);
    ASSERT_TRUE(r) << name << ": " << r.error().message;
    ASSERT_TRUE(r->contents.header);
    EXPECT_FALSE(r->contents.header->has_fuse_delay_ns()) << name << ": bundled clips predate the field";
    EXPECT_EQ(r->max_delay_ns, kRecordedFuseDelayNs) << name;
    EXPECT_EQ(r->max_delay_from, "graspctl's clips without it") << name;
    EXPECT_TRUE(r->comparison.match) << name << ": " << r->comparison.paired << " paired of "
                                     << r->comparison.stored;
    // Fused at once instead, the arm is extrapolated for many more frames: the replay did wait.
    ReplayOptions at_once;
    at_once.max_delay_ns = 0;
    auto other = replay_clip(bytes, at_once);
    ASSERT_TRUE(other);
    EXPECT_EQ(other->max_delay_from, "asked");
    EXPECT_LT(r->fuser_stats.extrapolated_frames, other->fuser_stats.extrapolated_frames) << name;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace graspd::recorder
