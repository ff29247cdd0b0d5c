// ClipWriter: partial-then-rename, the sync bound, and what a failing disk leaves behind.
#include "recorder/clip_writer.hpp"

#include <gtest/gtest.h>

#include <cerrno>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_recover.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/clip_scan.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;

// Writes n frames at 1 kHz starting at t0; returns the first error.
core::Status write_frames(ClipWriter& w, std::uint64_t n, core::Nanos t0) {
  for (std::uint64_t i = 0; i < n; ++i) {
    const core::Nanos t = t0 + static_cast<core::Nanos>(i) * kMs;
    core::Status st = w.append_raw(make_raw(v1::CLIP_DEVICE_CYBERGLOVE, i, t), t);
    if (st) st = w.append_raw(make_raw(v1::CLIP_DEVICE_GYPSY, i, t), t);
    if (st) st = w.append_frame(make_frame(i, t), t);
    if (!st) return st;
  }
  return core::ok_status();
}

TEST(ClipWriter, WritesPartialThenRenamesOnFinish) {
  TempDir dir;
  auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "S01-a30-t04", make_header("S01-a30-t04", 0), 0);
  ASSERT_TRUE(w) << w.error().message;
  ASSERT_TRUE(write_frames(**w, 50, 0));
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"S01-a30-t04.clip.partial"});
  auto path = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", 50 * kMs);
  ASSERT_TRUE(path) << path.error().message;
  EXPECT_EQ(*path, dir.file("S01-a30-t04.clip"));
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"S01-a30-t04.clip"});
  const ClipScan scan = scan_clip_file(*path);
  ASSERT_TRUE(scan.complete());
  EXPECT_EQ(scan.footer->frame_count(), 50u);
  EXPECT_EQ(scan.footer->raw_count(), 100u);
  EXPECT_EQ(scan.footer->raw_count_by_device(v1::CLIP_DEVICE_GYPSY), 50u);
  EXPECT_EQ(scan.footer->first_ns(), 0);
  EXPECT_EQ(scan.footer->last_ns(), 49 * kMs);
  EXPECT_EQ(scan.footer->SerializeAsString(), [&] {
    v1::ClipFooter ix = scan.index;
    ix.set_status(v1::CLIP_STATUS_COMPLETE);
    return ix.SerializeAsString();
  }()) << "the writer's footer is the index a reader rebuilds";
}

// Every byte appended at time t has been fsynced by the first append at or after t + interval.
TEST(ClipWriter, SyncsAtLeastEveryHundredMilliseconds) {
  TempDir dir;
  FaultyFileSystem fs(1ull << 40);
  auto w = ClipWriter::open(fs, dir.path(), "c", make_header("c", 0), 0);
  ASSERT_TRUE(w);
  const std::uint64_t syncs_after_open = fs.syncs();
  std::vector<std::pair<core::Nanos, std::uint64_t>> appended;  // (t, bytes written after it)
  std::vector<std::pair<core::Nanos, std::uint64_t>> synced;    // (t, bytes durable)
  std::uint64_t seen_syncs = fs.syncs();
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const core::Nanos t = static_cast<core::Nanos>(i) * kMs + (i % 7) * 100'000;  // jittered 1 kHz
    ASSERT_TRUE((*w)->append_frame(make_frame(i, t), t));
    if (fs.syncs() != seen_syncs) {
      seen_syncs = fs.syncs();
      synced.emplace_back(t, (*w)->bytes_written());
    }
    appended.emplace_back(t, (*w)->bytes_written());
  }
  EXPECT_GE(fs.syncs() - syncs_after_open, 19u);
  EXPECT_LE(fs.syncs() - syncs_after_open, 21u) << "not a sync per frame either";
  for (const auto& [t, bytes] : appended) {
    if (t + 100 * kMs > appended.back().first) break;
    bool durable = false;
    for (const auto& [ts, sb] : synced) durable = durable || (ts <= t + 100 * kMs + kMs && sb >= bytes);
    ASSERT_TRUE(durable) << "bytes appended at " << t << " ns not synced within 100 ms";
  }
}

TEST(ClipWriter, TickSyncsWhileIdle) {
  TempDir dir;
  FaultyFileSystem fs(1ull << 40);
  auto w = ClipWriter::open(fs, dir.path(), "c", make_header("c", 0), 0);
  ASSERT_TRUE(w);
  ASSERT_TRUE((*w)->append_frame(make_frame(0, kMs), kMs));
  const auto before = fs.syncs();
  ASSERT_TRUE((*w)->tick(50 * kMs));
  EXPECT_EQ(fs.syncs(), before);
  ASSERT_TRUE((*w)->tick(101 * kMs));
  EXPECT_EQ(fs.syncs(), before + 1);
}

TEST(ClipWriter, InjectedEnospcFailsTheTrialAndKeepsEarlierClips) {
  TempDir dir;
  FaultyFileSystem fs(200'000);
  fs.full_once = true;
  auto first = ClipWriter::open(fs, dir.path(), "t01", make_header("t01", 0), 0);
  ASSERT_TRUE(first);
  ASSERT_TRUE(write_frames(**first, 100, 0));
  ASSERT_TRUE((*first)->finish(v1::CLIP_STATUS_COMPLETE, "", 100 * kMs));

  auto second = ClipWriter::open(fs, dir.path(), "t02", make_header("t02", 0), 0);
  ASSERT_TRUE(second);
  const core::Status st = write_frames(**second, 100'000, 0);
  ASSERT_FALSE(st) << "the budget must run out";
  EXPECT_EQ(st.error().code, ENOSPC);
  EXPECT_NE(st.error().message.find("No space left on device (ENOSPC)"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("trial failed"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("t02"), std::string::npos) << st.error().message;
  EXPECT_TRUE((*second)->failed());
  EXPECT_FALSE((*second)->append_frame(make_frame(0, 0), 0)) << "the error is sticky";
  EXPECT_FALSE((*second)->finish(v1::CLIP_STATUS_COMPLETE, "", 0));

  const ClipScan one = scan_clip_file(dir.file("t01.clip"));
  EXPECT_TRUE(one.complete());
  EXPECT_EQ(one.index.frame_count(), 100u);
  // Space came back after the ENOSPC, so the failed footer fitted: a final clip that says failed.
  const ClipScan two = scan_clip_file(dir.file("t02.clip"));
  ASSERT_TRUE(two.complete()) << (two.first_bad ? two.first_bad->reason : "");
  EXPECT_EQ(two.footer->status(), v1::CLIP_STATUS_FAILED);
  EXPECT_NE(two.footer->status_text().find("ENOSPC"), std::string::npos);
  EXPECT_GT(two.index.frame_count(), 100u);
}

TEST(ClipWriter, WhenEvenTheFooterCannotBeWrittenThePartialStaysReadable) {
  TempDir dir;
  FaultyFileSystem fs(120'000);
  fs.full_is_sticky = true;
  auto w = ClipWriter::open(fs, dir.path(), "t03", make_header("t03", 0), 0);
  ASSERT_TRUE(w);
  const core::Status st = write_frames(**w, 100'000, 0);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("kept as " + dir.file("t03.clip.partial")), std::string::npos)
      << st.error().message;
  const ClipScan scan = scan_clip_file(dir.file("t03.clip.partial"));
  EXPECT_FALSE(scan.first_bad) << "cut back to whole chunks: " << scan.first_bad->reason;
  EXPECT_EQ(clip_state(scan), "unfinished");
  EXPECT_GT(scan.index.frame_count(), 0u);
}

TEST(ClipWriter, FsyncErrorFailsTheTrialNamingTheStep) {
  TempDir dir;
  FaultyFileSystem fs(1ull << 40);
  auto w = ClipWriter::open(fs, dir.path(), "t05", make_header("t05", 0), 0);
  ASSERT_TRUE(w);
  fs.fail_sync = true;
  const core::Status st = write_frames(**w, 500, 0);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, EIO);
  EXPECT_NE(st.error().message.find("fsync"), std::string::npos) << st.error().message;
  EXPECT_NE(st.error().message.find("trial failed"), std::string::npos);
}

TEST(ClipWriter, RenameErrorAtFinishIsReported) {
  TempDir dir;
  FaultyFileSystem fs(1ull << 40);
  auto w = ClipWriter::open(fs, dir.path(), "t06", make_header("t06", 0), 0);
  ASSERT_TRUE(w);
  ASSERT_TRUE(write_frames(**w, 10, 0));
  fs.fail_rename = true;
  auto r = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", 10 * kMs);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("rename"), std::string::npos) << r.error().message;
  EXPECT_TRUE(file_exists(dir.file("t06.clip.partial")));
}

// finish()'s footer reaches the kernel but its fsync fails: the file must not keep that COMPLETE footer (a reader
// would call the failed take complete); it is cut back to before it, and here, with every fsync failing, stays an
// unfinished .partial of whole chunks.
TEST(ClipWriter, AFooterWhoseFsyncFailsIsNotLeftCallingTheClipComplete) {
  TempDir dir;
  FaultyFileSystem fs(1ull << 40);
  auto w = ClipWriter::open(fs, dir.path(), "t08", make_header("t08", 0), 0);
  ASSERT_TRUE(w);
  ASSERT_TRUE(write_frames(**w, 10, 0));
  fs.fail_sync = true;
  auto r = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", 10 * kMs);
  ASSERT_FALSE(r);
  ASSERT_TRUE(file_exists(dir.file("t08.clip.partial")));
  auto data = read_whole_file(dir.file("t08.clip.partial"));
  ASSERT_TRUE(data);
  const ClipScan scan = scan_clip(*data);
  EXPECT_FALSE(scan.footer) << "a COMPLETE footer survived the failed fsync";
  EXPECT_FALSE(scan.first_bad) << scan.first_bad->reason;
  EXPECT_EQ(scan.index.frame_count(), 10u);
}

TEST(ClipWriter, DroppedWithoutFinishLeavesARecoverablePartial) {
  TempDir dir;
  {
    auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "t07", make_header("t07", 0), 0);
    ASSERT_TRUE(w);
    ASSERT_TRUE(write_frames(**w, 30, 0));
  }
  const ClipScan scan = scan_clip_file(dir.file("t07.clip.partial"));
  EXPECT_EQ(clip_state(scan), "unfinished");
  EXPECT_EQ(scan.index.frame_count(), 30u);
}

}  // namespace
}  // namespace graspd::recorder
