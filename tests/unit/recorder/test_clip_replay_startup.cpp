// clip replay of clips that carry the glove's start-up exchange (RawChunk.startup): the copies are counted, never
// decoded into frames; --capture-out opens each capture with them; and where the header names no glove options
// (as recorded clips do) the exchange says the record format.
#include <gtest/gtest.h>

#include "drivers/transport/capture.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_replay_capture.hpp"
#include "recorder/clip_replay_startup.hpp"
#include "tests/unit/recorder/replay_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace replay_testing;

TEST_F(ClipReplayTest, TheStartUpCopyIsCountedButNeverDecodedIntoFrames) {
  const auto frames = reference_frames(subject_, make_streams());
  auto r = replay_clip(write_clip(dir(), subject_, frames, {true, -1, true}));
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->glove.startup_chunks, startup_chunks().size());
  EXPECT_EQ(r->glove.records, static_cast<std::uint64_t>(kGloveRecords));  // the 2 start-up records are not here
  EXPECT_EQ(r->glove.chunks_to, 0u);
  EXPECT_EQ(r->glove.first_host_ns, make_streams().glove_bytes.front().first);
  EXPECT_EQ(r->frames.size(), frames.size());
  EXPECT_TRUE(r->comparison.match) << (r->comparison.first_mismatch ? r->comparison.first_mismatch->field : "");
}

TEST_F(ClipReplayTest, TheStartUpCopyOpensTheCaptureJustBeforeTheStream) {
  const auto frames = reference_frames(subject_, make_streams());
  const ClipContents clip = walk_clip(write_clip(dir(), subject_, frames, {true, -1, true}));
  const Nanos origin = earliest_raw_ns(clip);
  EXPECT_EQ(origin, std::min(make_streams().glove_bytes.front().first, make_streams().exo_bytes.front().first));
  const std::vector<v1::RawChunk> startup = startup_chunks();
  const Nanos span = startup.back().host_ns() - startup.front().host_ns();
  const Nanos lead = startup_lead_ns(clip);
  EXPECT_EQ(lead, span + kStartupGapNs);
  const auto cap = device_capture(clip, v1::CLIP_DEVICE_CYBERGLOVE, origin);
  ASSERT_TRUE(cap);
  auto parsed = drivers::transport::parse_capture(cap->text);
  ASSERT_TRUE(parsed) << parsed.error().message;
  ASSERT_EQ(parsed->chunks.size(), startup.size() + kGloveRecords);
  EXPECT_EQ(parsed->header.get_int("host_start_ns"), origin - lead);
  EXPECT_TRUE(parsed->header.get("startup"));
  for (std::size_t i = 0; i < startup.size(); ++i) {  // the exchange, spaced as recorded, from t = 0
    EXPECT_EQ(parsed->chunks[i].t_ns / core::kNsPerUs, (startup[i].host_ns() - startup.front().host_ns()) / core::kNsPerUs);
    EXPECT_EQ(parsed->chunks[i].dir == drivers::transport::Direction::to_device,
              startup[i].direction() == v1::RAW_DIRECTION_TO_DEVICE);
  }
  const auto& first_stream = parsed->chunks[startup.size()];  // the stream keeps host = host_start_ns + t
  EXPECT_EQ(first_stream.t_ns / core::kNsPerUs,
            (make_streams().glove_bytes.front().first - (origin - lead)) / core::kNsPerUs);
  const auto exo = device_capture(clip, v1::CLIP_DEVICE_GYPSY, origin);  // no start-up: same lead, lines up
  ASSERT_TRUE(exo);
  auto exo_parsed = drivers::transport::parse_capture(exo->text);
  ASSERT_TRUE(exo_parsed) << exo_parsed.error().message;
  EXPECT_EQ(exo_parsed->header.get_int("host_start_ns"), origin - lead);
  EXPECT_FALSE(exo_parsed->header.get("startup"));
}


TEST_F(ClipReplayTest, WhereTheHeaderIsSilentTheStartUpExchangeSaysTheGloveFormat) {
  const auto frames = reference_frames(subject_, make_streams());
  ClipOptions bare;
  bare.bare_glove_options = true;
  auto without = replay_clip(write_clip(dir(), subject_, frames, bare));
  ASSERT_TRUE(without) << without.error().message;
  // No options, no exchange: records of 22 sensors + timestamp + status read as plain 22-sensor ones fail.
  EXPECT_LT(without->glove.records, static_cast<std::uint64_t>(kGloveRecords / 10));
  EXPECT_FALSE(without->comparison.match);
  bare.with_startup = true;
  auto with = replay_clip(write_clip(dir(), subject_, frames, bare));
  ASSERT_TRUE(with) << with.error().message;
  EXPECT_EQ(with->glove.records, static_cast<std::uint64_t>(kGloveRecords));
  EXPECT_NE(with->glove.format.find("timestamp, status; from the start-up exchange"), std::string::npos)
      << with->glove.format;
  EXPECT_TRUE(with->comparison.match);
}

TEST(GloveStartupFormat, ReadsTheCommandsAndTheSensorAnswer) {
  ClipContents clip;
  auto add = [&](v1::RawDirection dir, std::string data, bool startup = true) {
    OffsetRaw o;
    o.raw.set_device(v1::CLIP_DEVICE_CYBERGLOVE);
    o.raw.set_direction(dir);
    o.raw.set_data(std::move(data));
    o.raw.set_startup(startup);
    clip.raw.push_back(o);
  };
  EXPECT_FALSE(glove_format_from_startup(clip).any());
  const auto to = v1::RAW_DIRECTION_TO_DEVICE, from = v1::RAW_DIRECTION_FROM_DEVICE;
  add(to, "\x03?S?N");  // several commands in one write
  add(from, std::string("\x03\0?S\x16\0?N\x12\0", 10));
  add(to, std::string("T\x04\x80\0\x01U\0D\x01", 9));
  add(to, "S");
  add(to, "U\x01", false);  // not a start-up copy: ignored
  GloveStartupFormat f = glove_format_from_startup(clip);
  EXPECT_EQ(f.sensors, 18);  // ?N, not ?S
  EXPECT_EQ(f.status, false);
  EXPECT_EQ(f.timestamp, true);
  EXPECT_FALSE(f.hires);
  add(to, "1eu1S");
  EXPECT_TRUE(glove_format_from_startup(clip).hires);
}

}  // namespace
}  // namespace graspd::recorder
