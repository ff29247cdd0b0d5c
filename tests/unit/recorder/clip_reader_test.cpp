// scan_clip: record-level checks on top of the container, on a real clip written by ClipWriter.
#include "recorder/clip_reader.hpp"
#include "recorder/clip_recover.hpp"

#include <functional>
#include <limits>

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
  footer.mutable_raw_count_by_device()->Resize(3, 0);
  footer.set_payload_bytes(header.size() + frame.size());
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

// `data` with its footer replaced by `footer` (and a trailer pointing at it).
std::vector<std::uint8_t> with_footer(const std::vector<std::uint8_t>& data, const v1::ClipFooter& footer) {
  const auto at = find_footer(data);
  EXPECT_TRUE(at);
  std::vector<std::uint8_t> out(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(at ? at->offset : 0));
  const std::uint64_t offset = out.size();
  append_chunk(out, ChunkType::footer, as_bytes(footer.SerializeAsString()));
  append_trailer(out, offset);
  return out;
}

TEST(ClipReader, EveryFooterCountIsCheckedItsTimesOffsetsAndIndexAreNot) {
  const auto good = small_clip_bytes();
  const ClipScan scan = scan_clip(good);
  ASSERT_TRUE(scan.complete());
  const v1::ClipFooter& f = *scan.footer;
  const std::uint64_t at = find_footer(good)->offset;
  struct Lie {
    std::function<void(v1::ClipFooter&)> change;
    std::string reason;
  };
  const std::vector<Lie> lies = {
      {[](v1::ClipFooter& x) { x.set_raw_count_by_device(1, 2); }, "footer says [0, 2, 0] raw chunks by device, "
                                                                   "the file holds [0, 3, 0]"},
      {[](v1::ClipFooter& x) { x.mutable_raw_count_by_device()->Resize(2, 0); },
       "footer says [0, 3] raw chunks by device, the file holds [0, 3, 0]"},
      {[](v1::ClipFooter& x) { x.set_startup_count(1); }, "footer says 1 start-up copies, the file holds 0"},
      {[&](v1::ClipFooter& x) { x.set_payload_bytes(f.payload_bytes() + 1); },
       fmt::format("footer says {} payload bytes, the file holds {}", f.payload_bytes() + 1, f.payload_bytes())},
      // The first disagreement in the order of the checks is the one named.
      {[](v1::ClipFooter& x) {
         x.set_payload_bytes(1);
         x.set_event_count(9);
       },
       "footer says 9 events, the file holds 2"},
  };
  for (const Lie& lie : lies) {
    v1::ClipFooter changed = f;
    lie.change(changed);
    const ClipScan bad = scan_clip(with_footer(good, changed));
    ASSERT_TRUE(bad.first_bad) << lie.reason;
    EXPECT_EQ(bad.first_bad->offset, at);
    EXPECT_EQ(bad.first_bad->reason, lie.reason);
    EXPECT_FALSE(bad.footer) << "a footer whose counts disagree is not kept";
    EXPECT_EQ(clip_state(bad), "damaged");
  }
  // Times, offsets and the seek index are the writer's: a footer that differs there reads complete, the rebuilt
  // index keeps the reader's own.
  v1::ClipFooter other = f;
  other.set_first_ns(f.first_ns() - 5);
  other.set_last_ns(f.last_ns() + 5);
  other.set_header_offset(99);
  other.clear_event_offsets();
  other.clear_frame_index();
  other.set_status(static_cast<v1::ClipStatus>(7));  // outside the enum
  const ClipScan read = scan_clip(with_footer(good, other));
  ASSERT_TRUE(read.complete()) << (read.first_bad ? read.first_bad->reason : "");
  EXPECT_EQ(read.index.first_ns(), f.first_ns());
  EXPECT_EQ(read.index.frame_index_size(), 1);
  EXPECT_EQ(clip_state(read), "unspecified");
}

TEST(ClipReader, BytesAfterTheTrailerAreARangeOfTheirOwnAndTheFooterStays) {
  const auto good = small_clip_bytes();
  auto data = good;
  const std::string junk = "GRASPCLP and more bytes that are no clip's";
  data.insert(data.end(), junk.begin(), junk.end());
  ClipScan scan;
  const auto read = frames_of(data, &scan);
  EXPECT_EQ(read.size(), 4u);
  ASSERT_TRUE(scan.footer) << "the footer and its trailer still close the clip";
  EXPECT_EQ(scan.footer->status(), v1::CLIP_STATUS_COMPLETE);
  EXPECT_EQ(scan.clip_end, good.size());
  ASSERT_EQ(scan.skipped.size(), 1u);
  EXPECT_EQ(scan.skipped[0].offset, good.size());
  EXPECT_EQ(scan.skipped[0].length, junk.size());
  EXPECT_EQ(scan.skipped[0].reason, fmt::format("{} bytes after the trailer", junk.size()));
  EXPECT_EQ(scan.skipped[0].frames_before, 4u);
  ASSERT_TRUE(scan.first_bad);
  EXPECT_EQ(scan.first_bad->offset, good.size());
  EXPECT_TRUE(scan.only_trailing_bytes());
  EXPECT_EQ(clip_state(scan), "damaged");
  // Recovery gives the clip back as it was: its footer and COMPLETE status, no RECOVERED event.
  auto r = recover_clip_bytes(data);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->bytes, good);
  EXPECT_EQ(r->dropped_bytes, junk.size());
  EXPECT_EQ(r->frames, 4u);
  // A footer whose trailer is not right after it is still bad from the footer's own offset.
  auto no_trailer = good;
  no_trailer.resize(good.size() - 3);
  const ClipScan cut = scan_clip(no_trailer);
  ASSERT_TRUE(cut.first_bad);
  EXPECT_EQ(cut.first_bad->offset, find_footer(good)->offset);
  EXPECT_EQ(cut.first_bad->reason, "footer not closing the file: after the footer: 13 bytes where the 16-byte "
                                   "trailer should end the file");
  EXPECT_FALSE(cut.footer);
}

// The header of a clip whose margin is negative or not finite is a bad chunk: the clip has no header, so every
// reader of it (info, verify, export, eval, recover) refuses it the same way.
TEST(ClipReader, ANegativeOrNonFiniteMarginMakesTheHeaderBad) {
  const struct {
    double margin;
    const char* shown;
  } cases[] = {{-0.1, "-0.1"}, {std::numeric_limits<double>::quiet_NaN(), "nan"},
               {std::numeric_limits<double>::infinity(), "inf"}, {-std::numeric_limits<double>::infinity(), "-inf"}};
  for (const auto& c : cases) {
    std::vector<std::uint8_t> f;
    append_preamble(f);
    v1::ClipHeader h = testing::make_header("x", 0);
    h.set_object_margin_m(c.margin);
    append_chunk(f, ChunkType::header, as_bytes(h.SerializeAsString()));
    append_chunk(f, ChunkType::frame, as_bytes(make_frame(0, 5).SerializeAsString()));
    const ClipScan scan = scan_clip(f);
    EXPECT_FALSE(scan.header) << c.shown;
    ASSERT_TRUE(scan.first_bad) << c.shown;
    EXPECT_EQ(scan.first_bad->offset, kPreambleSize);
    EXPECT_EQ(scan.first_bad->reason,
              fmt::format("header chunk: object_margin_m is {}, not a finite number >= 0", c.shown));
    EXPECT_EQ(scan.index.frame_count(), 0u) << "nothing is read without a header";
    EXPECT_EQ(clip_state(scan), "damaged");
    EXPECT_FALSE(recover_clip_bytes(f)) << c.shown;
  }
  std::vector<std::uint8_t> f;
  append_preamble(f);
  v1::ClipHeader h = testing::make_header("x", 0);
  h.set_object_margin_m(-0.0);  // == 0: no margin
  append_chunk(f, ChunkType::header, as_bytes(h.SerializeAsString()));
  EXPECT_TRUE(scan_clip(f).header);
}

}  // namespace
}  // namespace graspd::recorder
