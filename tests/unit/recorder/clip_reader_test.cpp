// scan_clip: record-level checks on top of the container, on a real clip written by ClipWriter.
#include "recorder/clip_reader.hpp"
#include "recorder/clip_recover.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using testing::make_frame;
using testing::small_clip_bytes;

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(ClipReader, ReadsBackEveryRecordOfAWrittenClip) {
  const auto data = small_clip_bytes();
  std::vector<v1::ClipFrame> frames;
  int raws = 0;
  ScanVisitors v;
  v.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { frames.push_back(f); };
  v.on_raw = [&](const v1::RawChunk&, std::uint64_t) { ++raws; };
  const ClipScan scan = scan_clip(data, v);
  ASSERT_TRUE(scan.complete()) << (scan.first_bad ? scan.first_bad->reason : "");
  EXPECT_EQ(clip_state(scan), "complete");
  ASSERT_TRUE(scan.header);
  EXPECT_EQ(scan.header->trial_id(), "small");
  EXPECT_EQ(scan.header->angle_deg(), 30.0);
  EXPECT_EQ(raws, 3);
  ASSERT_EQ(frames.size(), 4u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].SerializeAsString(), make_frame(i, frames[i].t_ns()).SerializeAsString()) << "frame " << i;
  }
  ASSERT_EQ(scan.events.size(), 2u);
  EXPECT_EQ(scan.events[0].kind(), v1::TRIAL_EVENT_START);
  EXPECT_EQ(scan.footer->frame_count(), 4u);
  EXPECT_EQ(scan.footer->raw_count_by_device(v1::CLIP_DEVICE_CYBERGLOVE), 3u);
  EXPECT_EQ(scan.footer->status(), v1::CLIP_STATUS_COMPLETE);
  EXPECT_EQ(scan.index.frame_index_size(), 1);
  EXPECT_EQ(scan.footer->frame_index(0).offset(), scan.index.frame_index(0).offset());
}

TEST(ClipReader, PayloadThatIsNotItsRecordIsBadAtItsOffset) {
  std::vector<std::uint8_t> f;
  append_preamble(f);
  const std::string header = testing::make_header("x", 0).SerializeAsString();
  append_chunk(f, ChunkType::header, as_bytes(header));
  const std::uint64_t at = f.size();
  const std::string junk = "\xff\xff\xff\xff";  // an invalid tag: not a ClipFrame
  append_chunk(f, ChunkType::frame, as_bytes(junk));
  const ClipScan scan = scan_clip(f);
  ASSERT_TRUE(scan.first_bad);
  EXPECT_EQ(scan.first_bad->offset, at);
  EXPECT_NE(scan.first_bad->reason.find("graspd.v1.ClipFrame"), std::string::npos) << scan.first_bad->reason;
  EXPECT_EQ(scan.good_end, at);
  EXPECT_EQ(clip_state(scan), "damaged");
}

TEST(ClipReader, ClipMustStartWithItsHeader) {
  std::vector<std::uint8_t> f;
  append_preamble(f);
  const std::string frame = make_frame(0, 5).SerializeAsString();
  append_chunk(f, ChunkType::frame, as_bytes(frame));
  const ClipScan scan = scan_clip(f);
  ASSERT_TRUE(scan.first_bad);
  EXPECT_EQ(scan.first_bad->offset, kPreambleSize);
  EXPECT_NE(scan.first_bad->reason.find("header"), std::string::npos);
}

TEST(ClipReader, FooterCountsMustMatchTheFile) {
  std::vector<std::uint8_t> f;
  append_preamble(f);
  const std::string header = testing::make_header("x", 0).SerializeAsString();
  append_chunk(f, ChunkType::header, as_bytes(header));
  const std::string frame = make_frame(0, 5).SerializeAsString();
  append_chunk(f, ChunkType::frame, as_bytes(frame));
  v1::ClipFooter footer;
  footer.set_chunk_count(2);
  footer.set_frame_count(7);  // a lie
  const std::uint64_t at = f.size();
  append_chunk(f, ChunkType::footer, as_bytes(footer.SerializeAsString()));
  append_trailer(f, at);
  const ClipScan scan = scan_clip(f);
  ASSERT_TRUE(scan.first_bad);
  EXPECT_EQ(scan.first_bad->offset, at);
  EXPECT_NE(scan.first_bad->reason.find("footer says 7 frames, the file holds 1"), std::string::npos)
      << scan.first_bad->reason;
}

TEST(ClipReader, UnfinishedClipIsReadToItsLastChunk) {
  auto data = small_clip_bytes();
  const auto footer = find_footer(data);
  ASSERT_TRUE(footer);
  data.resize(footer->offset);
  const ClipScan scan = scan_clip(data);
  EXPECT_FALSE(scan.first_bad);
  EXPECT_FALSE(scan.footer);
  EXPECT_EQ(scan.end, ScanEnd::end_of_data);
  EXPECT_EQ(scan.index.frame_count(), 4u);
  EXPECT_EQ(clip_state(scan), "unfinished");
}

TEST(ClipReader, CutAtEveryOffsetNeverCrashesAndKeepsWholeFrames) {
  const auto full = small_clip_bytes();
  std::vector<std::uint64_t> frame_ends;  // end offset of each frame chunk
  ChunkReader r(full);
  while (auto c = r.next()) {
    if (c->type == ChunkType::frame) frame_ends.push_back(c->end());
  }
  const std::uint64_t footer_end = find_footer(full)->end();
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const std::span<const std::uint8_t> f(full.data(), cut);
    const ClipScan scan = scan_clip(f);
    ASSERT_FALSE(scan.complete()) << "cut " << cut;
    std::uint64_t expect_frames = 0;
    for (auto e : frame_ends) expect_frames += e <= cut ? 1 : 0;
    EXPECT_EQ(scan.index.frame_count(), expect_frames) << "cut " << cut;
    EXPECT_LE(scan.good_end, cut);
    if (scan.first_bad && scan.header) {
      // Cut inside a chunk: the bad one is where the good ones end. Cut inside the trailer: the footer it leaves
      // without its trailer.
      const std::uint64_t expect = cut >= footer_end ? find_footer(full)->offset : scan.good_end;
      EXPECT_EQ(scan.first_bad->offset, expect) << "cut " << cut;
    }
  }
}

TEST(ClipReader, BitFlipAnywhereIsReported) {
  const auto good = small_clip_bytes();
  for (std::size_t at = 0; at < good.size(); ++at) {
    auto f = good;
    f[at] ^= 0x10;
    const ClipScan scan = scan_clip(f);
    ASSERT_TRUE(scan.first_bad) << "flip at " << at;
    EXPECT_LE(scan.first_bad->offset, at) << "flip at " << at;
    EXPECT_FALSE(scan.complete());
  }
}

// The offset and end of each chunk of a type, in file order.
std::vector<std::pair<std::uint64_t, std::uint64_t>> chunks_of(const std::vector<std::uint8_t>& data, ChunkType type) {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
  ChunkReader r(data);
  while (auto c = r.next()) {
    if (c->type == type) out.emplace_back(c->offset, c->end());
  }
  return out;
}

std::vector<v1::ClipFrame> frames_of(std::span<const std::uint8_t> data, ClipScan* scan_out = nullptr) {
  std::vector<v1::ClipFrame> frames;
  ScanVisitors v;
  v.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { frames.push_back(f); };
  ClipScan scan = scan_clip(data, v);
  if (scan_out) *scan_out = std::move(scan);
  return frames;
}

TEST(ClipReader, ABadChunkIsSkippedAndTheFramesAfterItAreRead) {
  auto data = small_clip_bytes();
  const auto frames = chunks_of(data, ChunkType::frame);
  ASSERT_EQ(frames.size(), 4u);
  data[frames[1].first + 9] ^= 0x04;  // inside frame 1's payload: its CRC fails
  ClipScan scan;
  const auto read = frames_of(data, &scan);
  ASSERT_EQ(read.size(), 3u);
  for (std::size_t i = 0, f = 0; i < 4; ++i) {
    if (i == 1) continue;
    EXPECT_EQ(read[f].SerializeAsString(), make_frame(i, read[f].t_ns()).SerializeAsString()) << "frame " << i;
    ++f;
  }
  ASSERT_EQ(scan.skipped.size(), 1u);
  EXPECT_EQ(scan.skipped[0].offset, frames[1].first);
  EXPECT_EQ(scan.skipped[0].length, frames[1].second - frames[1].first);
  EXPECT_EQ(scan.skipped[0].frames_before, 1u);
  EXPECT_NE(scan.skipped[0].reason.find("CRC32C mismatch in frame chunk"), std::string::npos) << scan.skipped[0].reason;
  ASSERT_TRUE(scan.first_bad);
  EXPECT_EQ(scan.first_bad->offset, frames[1].first);
  EXPECT_TRUE(scan.footer);  // the writer's footer, as found after the damage
  EXPECT_FALSE(scan.complete());
  EXPECT_EQ(clip_state(scan), "damaged");
  EXPECT_EQ(scan.frames_after_damage(), 2u);
  const std::string text = damage_text(scan);
  EXPECT_NE(text.find(fmt::format("bad chunk at offset {}", frames[1].first)), std::string::npos) << text;
  EXPECT_NE(text.find("3 frames read: 1 before the first bad chunk, 2 after"), std::string::npos) << text;
}

TEST(ClipReader, GarbageBetweenChunksIsSkippedToTheByte) {
  const auto good = small_clip_bytes();
  const auto frames = chunks_of(good, ChunkType::frame);
  const std::uint64_t at = frames[2].first;
  auto data = good;
  const std::vector<std::uint8_t> junk = {0x13, 0x00, 0x00, 0x00, 0x02, 'n', 'o', 'i', 's', 'e', 0xff, 0x00, 0x7f};
  data.insert(data.begin() + static_cast<std::ptrdiff_t>(at), junk.begin(), junk.end());
  ClipScan scan;
  const auto read = frames_of(data, &scan);
  EXPECT_EQ(read.size(), 4u);  // nothing of the clip itself was lost
  // The junk, then the footer: its trailer still points where the footer was before the bytes went in.
  ASSERT_EQ(scan.skipped.size(), 2u);
  EXPECT_EQ(scan.skipped[0].offset, at);
  EXPECT_EQ(scan.skipped[0].length, junk.size());
  const auto footer = find_footer(good);
  ASSERT_TRUE(footer);
  EXPECT_EQ(scan.skipped[1].offset, footer->offset + junk.size());
  EXPECT_EQ(scan.skipped[1].length, good.size() - footer->offset);
  EXPECT_NE(scan.skipped[1].reason.find("footer not closing the file: trailer points at offset"), std::string::npos)
      << scan.skipped[1].reason;
  EXPECT_EQ(scan.frames_after_damage(), 2u);
  // Recovery keeps every chunk of the clip and none of the junk.
  auto r = recover_clip_bytes(data);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->frames, 4u);
  EXPECT_TRUE(scan_clip(r->bytes).complete());
}

TEST(ClipReader, AFlipAfterTheHeaderCostsAtMostTheChunkItHits) {
  const auto good = small_clip_bytes();
  const auto header = chunks_of(good, ChunkType::header);
  ASSERT_EQ(header.size(), 1u);
  const auto originals = frames_of(good);
  ASSERT_EQ(originals.size(), 4u);
  for (std::size_t at = header[0].second; at < good.size(); ++at) {
    auto f = good;
    f[at] ^= 0x10;
    ClipScan scan;
    const auto read = frames_of(f, &scan);
    ASSERT_TRUE(scan.header) << "flip at " << at;
    ASSERT_TRUE(scan.first_bad) << "flip at " << at;
    EXPECT_GE(read.size(), originals.size() - 1) << "flip at " << at;
    // Whatever was read is a frame of the clip, in order.
    std::size_t o = 0;
    for (const auto& r : read) {
      while (o < originals.size() && originals[o].SerializeAsString() != r.SerializeAsString()) ++o;
      ASSERT_LT(o, originals.size()) << "flip at " << at << ": a frame that is not the clip's";
      ++o;
    }
    ASSERT_FALSE(scan.skipped.empty()) << "flip at " << at;
    EXPECT_LE(scan.skipped.front().offset, at) << "flip at " << at;
  }
}

}  // namespace
}  // namespace graspd::recorder
