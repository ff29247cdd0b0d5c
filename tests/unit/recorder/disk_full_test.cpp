// Disk full on a real filesystem: a 1 MiB tmpfs. The trial fails with a clear message; earlier clips and the
// session manifest stay intact. Needs root and mount(2); skips with the reason when the machine refuses.
#include <sys/mount.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/session_manifest.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;

class DiskFull : public ::testing::Test {
 protected:
  void SetUp() override {
    if (::mount("tmpfs", dir_.path().c_str(), "tmpfs", 0, "size=1m") != 0) {
      GTEST_SKIP() << "cannot mount a 1 MiB tmpfs on " << dir_.path() << ": " << std::strerror(errno)
                   << " (the injected-ENOSPC twin in clip_writer_test covers this path)";
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(dir_.path().c_str(), MNT_DETACH);
  }
  const std::string& dir() const { return dir_.path(); }

 private:
  TempDir dir_;
  bool mounted_ = false;
};

core::Status record(ClipWriter& w, std::uint64_t frames) {
  for (std::uint64_t i = 0; i < frames; ++i) {
    const core::Nanos t = static_cast<core::Nanos>(i) * kMs;
    core::Status st = w.append_raw(make_raw(v1::CLIP_DEVICE_CYBERGLOVE, i, t), t);
    if (st) st = w.append_raw(make_raw(v1::CLIP_DEVICE_GYPSY, i, t), t);
    if (st) st = w.append_frame(make_frame(i, t), t);
    if (!st) return st;
  }
  return core::ok_status();
}

ClipScan scan_path(const std::string& path) {
  auto data = read_whole_file(path);
  return data ? scan_clip(*data) : ClipScan{};
}

TEST_F(DiskFull, TrialFailsEarlierClipAndManifestSurvive) {
  auto& fs = PosixFileSystem::instance();
  SessionManifest manifest;
  manifest.session_id = "full";
  manifest.subject_id = "S01";
  manifest.object_name = "cup";

  auto first = ClipWriter::open(fs, dir(), "t01", make_header("t01", 0), 0);
  ASSERT_TRUE(first) << first.error().message;
  ASSERT_TRUE(record(**first, 200));
  ASSERT_TRUE((*first)->finish(v1::CLIP_STATUS_COMPLETE, "", 200 * kMs));
  manifest.upsert({"t01", "t01.clip", 0.0, 1, "complete", 200, 200 * kMs, ""});
  manifest.upsert({"t02", "t02.clip", 0.0, 2, "recording", 0, 0, ""});
  ASSERT_TRUE(save_manifest(fs, dir(), manifest));

  auto second = ClipWriter::open(fs, dir(), "t02", make_header("t02", 0), 0);
  ASSERT_TRUE(second) << second.error().message;
  const core::Status st = record(**second, 1'000'000);  // ~560 MB: far past 1 MiB
  ASSERT_FALSE(st) << "a 1 MiB tmpfs must fill up";
  EXPECT_EQ(st.error().code, ENOSPC);
  EXPECT_NE(st.error().message.find("No space left on device (ENOSPC)"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("clip t02"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("trial failed"), std::string::npos) << st.error().message;

  const ClipScan one = scan_path(dir() + "/t01.clip");
  EXPECT_TRUE(one.complete());
  EXPECT_EQ(one.index.frame_count(), 200u);

  // Whatever the full disk let it finish, the failed trial's file reads cleanly to its last whole chunk.
  const bool sealed = file_exists(dir() + "/t02.clip");
  const ClipScan two = scan_path(dir() + (sealed ? "/t02.clip" : "/t02.clip.partial"));
  EXPECT_FALSE(two.first_bad) << two.first_bad->reason;
  EXPECT_GT(two.index.frame_count(), 200u);
  if (sealed) {
    EXPECT_EQ(two.footer->status(), v1::CLIP_STATUS_FAILED);
  }

  manifest.upsert({"t02", sealed ? "t02.clip" : "t02.clip.partial", 0.0, 2, "failed", two.index.frame_count(), 0,
                   st.error().message});
  const core::Status saved = save_manifest(fs, dir(), manifest);
  auto back = load_manifest(dir());
  ASSERT_TRUE(back) << "the manifest must stay readable: " << back.error().message;
  EXPECT_EQ(back->find("t01")->status, "complete");
  EXPECT_EQ(back->find("t02")->status, saved ? "failed" : "recording");
}

}  // namespace
}  // namespace graspd::recorder
