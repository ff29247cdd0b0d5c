// Recovery: an unfinished or damaged clip becomes a final clip holding every good chunk (those after the damage too).
#include "recorder/clip_recover.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "recorder/clip_writer.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;

TEST(ClipRecover, CutAtEveryOffsetRecoversTheWholeChunksBeforeIt) {
  const auto full = small_clip_bytes();
  const auto footer = find_footer(full);
  ASSERT_TRUE(footer);
  for (std::size_t cut = 0; cut < footer->offset + 3; ++cut) {
    const std::span<const std::uint8_t> f(full.data(), cut);
    const ClipScan before = scan_clip(f);
    auto r = recover_clip_bytes(f);
    if (!before.header) {
      ASSERT_FALSE(r) << "cut " << cut;
      EXPECT_NE(r.error().message.find("no good header"), std::string::npos);
      continue;
    }
    ASSERT_TRUE(r) << "cut " << cut << ": " << r.error().message;
    const ClipScan after = scan_clip(r->bytes);
    ASSERT_TRUE(after.complete()) << "cut " << cut << ": " << after.first_bad->reason;
    EXPECT_EQ(after.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
    EXPECT_EQ(after.index.frame_count(), before.index.frame_count()) << "cut " << cut;
    EXPECT_EQ(r->kept_bytes, before.good_end);
    EXPECT_EQ(r->kept_bytes + r->dropped_bytes, cut);
    ASSERT_FALSE(after.events.empty());
    EXPECT_EQ(after.events.back().kind(), v1::TRIAL_EVENT_RECOVERED);
    // The kept prefix is byte for byte the original.
    EXPECT_TRUE(std::equal(f.begin(), f.begin() + static_cast<std::ptrdiff_t>(r->kept_bytes), r->bytes.begin()));
  }
}

TEST(ClipRecover, CompleteClipHasNothingToRecover) {
  const auto full = small_clip_bytes();
  auto r = recover_clip_bytes(full);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("complete"), std::string::npos);
}

TEST(ClipRecover, BitFlipInTheMiddleSkipsThatChunkKeepsTheRestAndNamesIt) {
  auto data = small_clip_bytes();
  std::vector<std::uint64_t> frames;
  ChunkReader reader(data);
  while (auto c = reader.next()) {
    if (c->type == ChunkType::frame) frames.push_back(c->offset);
  }
  ASSERT_GE(frames.size(), 3u);
  data[frames[2] + 7] ^= 0x01;
  auto r = recover_clip_bytes(data);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_TRUE(r->cut_at);
  EXPECT_EQ(r->cut_at->offset, frames[2]);
  EXPECT_EQ(r->frames, frames.size() - 1);  // the frames after the bad chunk are kept too
  ASSERT_EQ(r->skipped.size(), 1u);
  EXPECT_EQ(r->skipped[0].offset, frames[2]);
  // The recovered clip is whole and final: every chunk checks, the footer's counts are its own.
  const ClipScan back = scan_clip(r->bytes);
  EXPECT_TRUE(back.complete()) << (back.first_bad ? back.first_bad->reason : "");
  ASSERT_TRUE(back.footer);
  EXPECT_EQ(back.footer->status(), v1::CLIP_STATUS_INCOMPLETE);
  EXPECT_EQ(back.index.frame_count(), frames.size() - 1);
  // The footer's index is the recovered file's own: its offsets moved up by the bytes skipped before them.
  std::vector<std::uint64_t> kept_frames;
  ChunkReader kept(r->bytes);
  while (auto c = kept.next()) {
    if (c->type == ChunkType::frame) kept_frames.push_back(c->offset);
  }
  ASSERT_GT(back.footer->frame_index_size(), 0);
  for (const auto& e : back.footer->frame_index()) {
    EXPECT_NE(std::find(kept_frames.begin(), kept_frames.end(), e.offset()), kept_frames.end()) << e.offset();
  }
  std::vector<std::uint64_t> kept_events;
  ChunkReader again(r->bytes);
  while (auto c = again.next()) {
    if (c->type == ChunkType::event) kept_events.push_back(c->offset);
  }
  for (std::uint64_t off : back.footer->event_offsets()) {
    EXPECT_NE(std::find(kept_events.begin(), kept_events.end(), off), kept_events.end()) << off;
  }
  ASSERT_FALSE(back.events.empty());
  const std::string text = back.events.back().text();
  EXPECT_NE(text.find(fmt::format("at offset {}", frames[2])), std::string::npos) << text;
  EXPECT_NE(text.find("skipped"), std::string::npos) << text;
}

TEST(ClipRecover, PartialFileBecomesTheFinalClip) {
  TempDir dir;
  {
    auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "t09", make_header("t09", 0), 0);
    ASSERT_TRUE(w);
    for (std::uint64_t i = 0; i < 20; ++i) ASSERT_TRUE((*w)->append_frame(make_frame(i, i * 1000), i * 1000));
  }
  const std::string partial = dir.file("t09.clip.partial");
  EXPECT_EQ(default_recovered_path(partial), dir.file("t09.clip"));
  auto r = recover_clip_file(PosixFileSystem::instance(), partial, default_recovered_path(partial), true);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"t09.clip"});
  auto data = read_whole_file(dir.file("t09.clip"));
  ASSERT_TRUE(data);
  const ClipScan scan = scan_clip(*data);
  ASSERT_TRUE(scan.complete());
  EXPECT_EQ(scan.index.frame_count(), 20u);
  EXPECT_EQ(clip_state(scan), "incomplete");
}

TEST(ClipRecover, RefusesToOverwriteAnExistingClip) {
  TempDir dir;
  {
    auto w = ClipWriter::open(PosixFileSystem::instance(), dir.path(), "t10", make_header("t10", 0), 0);
    ASSERT_TRUE(w);
  }
  const std::string partial = dir.file("t10.clip.partial");
  ASSERT_TRUE(recover_clip_file(PosixFileSystem::instance(), partial, dir.file("out.clip"), false));
  auto again = recover_clip_file(PosixFileSystem::instance(), partial, dir.file("out.clip"), false);
  ASSERT_FALSE(again);
  EXPECT_NE(again.error().message.find("already exists"), std::string::npos);
  EXPECT_TRUE(file_exists(partial));
}

}  // namespace
}  // namespace graspd::recorder
