// clip replay on clips written in the test with ClipWriter: glove records and exoskeleton frames made by the
// codecs' encoders, the stored frames fused from the same values (not from the bytes). Replay must decode the
// bytes back to the same samples and re-fuse to the stored frames; damage must be reported and survived.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/subject.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/transport/capture.hpp"
#include "fusion/fuser.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_replay_capture.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session.hpp"
#include "tests/unit/recorder/replay_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace replay_testing;

TEST_F(ClipReplayTest, ReplayDecodesEveryRecordAndReproducesTheStoredFrames) {
  const auto frames = reference_frames(subject_, make_streams());
  ASSERT_GT(frames.size(), 100u);
  auto r = replay_clip(write_clip(dir(), subject_, frames));
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->glove.records, static_cast<std::uint64_t>(kGloveRecords));
  EXPECT_EQ(r->exo.records, static_cast<std::uint64_t>(kExoFrames));
  EXPECT_EQ(r->glove.discarded_bytes + r->glove.bad_records + r->exo.discarded_bytes + r->exo.bad_records, 0u);
  EXPECT_EQ(r->glove.gaps + r->exo.gaps, 0u);
  EXPECT_TRUE(r->contents.skipped.empty());
  const FrameComparison& c = r->comparison;
  EXPECT_TRUE(c.match) << (c.first_mismatch ? c.first_mismatch->field : "");
  EXPECT_EQ(c.stored, frames.size());
  EXPECT_EQ(c.replayed, frames.size());
  EXPECT_EQ(c.paired, frames.size());
  for (const FieldDelta& f : c.fields) {  // the glove's angles and cf come from the bytes alone: exact
    if (f.field == "hand_rad" || f.field == "cf") {
      EXPECT_EQ(f.max_abs, 0.0) << f.field;
    }
  }
  // The fixture's frames were fused by a Fuser that started with the take (cold clocks); replayed that way too,
  // the same samples through the same Fuser give every field exactly.
  ReplayOptions cold;
  cold.warm_clocks = false;
  auto exact = replay_clip(write_clip(dir(), subject_, frames), cold);
  ASSERT_TRUE(exact) << exact.error().message;
  EXPECT_TRUE(exact->comparison.match);
  for (const FieldDelta& f : exact->comparison.fields) EXPECT_EQ(f.max_abs, 0.0) << f.field;
  EXPECT_EQ(exact->clocks.glove.prior_observations, 0u);
}

TEST_F(ClipReplayTest, FramesFusedWithAnotherCalibrationAreAMismatchAtTheFirstFrame) {
  core::Subject other = subject_;
  for (double& o : other.glove.offset) o += 3.0;  // the stored frames came from another glove calibration
  const auto frames = reference_frames(other, make_streams());
  auto r = replay_clip(write_clip(dir(), subject_, frames));
  ASSERT_TRUE(r) << r.error().message;
  const FrameComparison& c = r->comparison;
  EXPECT_FALSE(c.match);
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->frame, 0u);
  EXPECT_EQ(c.first_mismatch->t_ns, frames.front().t_ns);
  EXPECT_TRUE(c.first_mismatch->field == "fingertips" || c.first_mismatch->field == "hand_rad")
      << c.first_mismatch->field;
}

TEST_F(ClipReplayTest, ACorruptRawChunkIsReportedByOffsetAndReplayCarriesOn) {
  const auto frames = reference_frames(subject_, make_streams());
  std::vector<std::uint8_t> bytes = write_clip(dir(), subject_, frames);
  const ClipContents clean = walk_clip(bytes);
  std::size_t victim = 0;  // the 40th glove chunk
  for (std::size_t i = 0, n = 0; i < clean.raw.size(); ++i) {
    if (clean.raw[i].raw.device() == v1::CLIP_DEVICE_CYBERGLOVE && n++ == 40) victim = i;
  }
  const std::uint64_t offset = clean.raw[victim].offset;
  const std::uint64_t next_chunk = offset + kChunkOverhead + load_u32_le(bytes.data() + offset);
  bytes[offset + 12] ^= 0x55;  // inside the payload: the chunk's CRC32C no longer matches
  auto r = replay_clip(bytes);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->contents.skipped.size(), 1u);
  EXPECT_EQ(r->contents.skipped[0].bad.offset, offset);
  EXPECT_EQ(r->contents.skipped[0].bad.reason.rfind("CRC32C mismatch in raw chunk: stored 0x", 0), 0u)
      << r->contents.skipped[0].bad.reason;
  EXPECT_EQ(r->contents.skipped[0].resumed_at, next_chunk);  // the hunt found the very next chunk
  EXPECT_EQ(r->glove.records, static_cast<std::uint64_t>(kGloveRecords - 1));  // every other record decoded
  EXPECT_EQ(r->exo.records, static_cast<std::uint64_t>(kExoFrames));
  EXPECT_TRUE(r->contents.footer);                                              // read on to the end
  EXPECT_EQ(r->frames.size(), frames.size() - 1);
  EXPECT_EQ(r->comparison.stored_only, 1u);  // the lost record's frame
  EXPECT_FALSE(r->comparison.match);
}

TEST_F(ClipReplayTest, BadDeviceBytesAreCountedWithTheOffsetOfTheirChunk) {
  const auto frames = reference_frames(subject_, make_streams());
  const std::vector<std::uint8_t> bytes = write_clip(dir(), subject_, frames, {true, 25});
  const ClipContents clip = walk_clip(bytes);
  std::uint64_t expected = 0;
  for (std::size_t i = 0, n = 0; i < clip.raw.size(); ++i) {
    if (clip.raw[i].raw.device() == v1::CLIP_DEVICE_CYBERGLOVE && n++ == 25) expected = clip.raw[i].offset;
  }
  auto r = replay_clip(bytes);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->contents.skipped.empty());  // the container is fine; the device bytes are not
  EXPECT_EQ(r->glove.records, static_cast<std::uint64_t>(kGloveRecords - 1));
  EXPECT_GT(r->glove.discarded_bytes + r->glove.bad_records, 0u);
  ASSERT_FALSE(r->glove.bad_chunk_offsets.empty());
  EXPECT_EQ(r->glove.bad_chunk_offsets.front(), expected);
}

TEST_F(ClipReplayTest, AClipWithoutRawChunksForADeviceSaysSo) {
  const auto frames = reference_frames(subject_, make_streams());
  auto r = replay_clip(write_clip(dir(), subject_, frames, {false, -1}));
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->exo.chunks_from, 0u);
  EXPECT_TRUE(r->exo.in_header);
  EXPECT_FALSE(r->re_fused);
  EXPECT_FALSE(r->comparison.match);
  const bool said = std::any_of(r->notes.begin(), r->notes.end(), [](const std::string& n) {
    return n.find("no raw chunks for gypsy") != std::string::npos;
  });
  EXPECT_TRUE(said);
}

TEST_F(ClipReplayTest, EachDeviceStreamBecomesACaptureWithItsOptionsAndBytes) {
  const auto frames = reference_frames(subject_, make_streams());
  const ClipContents clip = walk_clip(write_clip(dir(), subject_, frames));
  const Nanos origin = earliest_raw_ns(clip);
  const auto cap = device_capture(clip, v1::CLIP_DEVICE_CYBERGLOVE, origin);
  ASSERT_TRUE(cap);
  auto parsed = drivers::transport::parse_capture(cap->text);
  ASSERT_TRUE(parsed) << parsed.error().message;
  EXPECT_EQ(parsed->header.get("device"), "cyberglove");
  EXPECT_EQ(parsed->header.get_int("sensors"), 22);
  EXPECT_EQ(parsed->header.get_int("timestamp"), 1);
  EXPECT_EQ(parsed->header.get_int("host_start_ns"), origin);
  std::vector<std::uint8_t> expected;
  for (const auto& [t, b] : make_streams().glove_bytes) expected.insert(expected.end(), b.begin(), b.end());
  EXPECT_EQ(parsed->device_bytes(), expected);
  EXPECT_EQ(parsed->chunks.size(), static_cast<std::size_t>(kGloveRecords));
  EXPECT_EQ(parsed->chunks[3].t_ns / core::kNsPerUs, (make_streams().glove_bytes[3].first - origin) / core::kNsPerUs);
}

TEST(ClipReplayCompare, AMovedWristIsTheFirstMismatchAtItsFrame) {
  std::vector<fusion::FusedFrame> replayed(20);
  std::vector<v1::ClipFrame> stored;
  for (std::size_t i = 0; i < replayed.size(); ++i) {
    replayed[i].t_ns = static_cast<Nanos>(i) * 10 * core::kNsPerMs;
    replayed[i].wrist = {0.1 * static_cast<double>(i), 0.2, 0.3};
    stored.push_back(to_clip_frame(replayed[i], 22));
  }
  stored[12].set_wrist(2, 0.3 + 0.006);  // 6 mm: over the 5 mm tolerance
  stored[15].set_wrist(2, 0.3 + 0.004);  // 4 mm: within it
  const FrameComparison c = compare_frames(stored, replayed, ReplayTolerance{});
  EXPECT_FALSE(c.match);
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->frame, 12u);
  EXPECT_EQ(c.first_mismatch->field, "wrist");
  EXPECT_NEAR(c.first_mismatch->delta, 0.006, 1e-12);
  EXPECT_EQ(c.paired, 20u);
}

TEST(ClipReplayCompare, AMissingFrameInsideTheClipIsAMismatchButOneAtTheEndIsNot) {
  std::vector<fusion::FusedFrame> replayed(30);
  std::vector<v1::ClipFrame> stored;
  for (std::size_t i = 0; i < replayed.size(); ++i) {
    replayed[i].t_ns = static_cast<Nanos>(i) * 10 * core::kNsPerMs;
    stored.push_back(to_clip_frame(replayed[i], 22));
  }
  std::vector<fusion::FusedFrame> short_end(replayed.begin(), replayed.end() - 1);
  EXPECT_TRUE(compare_frames(stored, short_end, ReplayTolerance{}).match);
  std::vector<fusion::FusedFrame> hole = replayed;
  hole.erase(hole.begin() + 15);
  const FrameComparison c = compare_frames(stored, hole, ReplayTolerance{});
  EXPECT_FALSE(c.match);
  EXPECT_EQ(c.unpaired_inside, 1u);
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->frame, 15u);
  EXPECT_EQ(c.first_mismatch->field, "unpaired");
}

}  // namespace
}  // namespace graspd::recorder
