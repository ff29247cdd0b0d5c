// Clip replay of a take whose glove was lost and reconnected mid-trial: the take holds glove records, then the
// reconnect's start-up exchange (host→device commands and the glove's replies), then records again. Both stretches
// of records are the take's frames; only the replies inside the exchange are not records.
#include <gtest/gtest.h>

#include <tuple>

#include "recorder/clip_frame.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/replay_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace replay_testing;
constexpr Nanos kMs = core::kNsPerMs;
constexpr int kLostFrom = 60, kLostTo = 75;  // glove records the unplugged glove never sent

struct Chunk {
  Nanos t;
  v1::ClipDevice device;
  v1::RawDirection dir;
  std::string data;
};

// The reconnect's exchange, between the last record before the loss and the first after it.
std::vector<Chunk> reconnect_exchange(Nanos at, std::size_t& reply_bytes) {
  const auto to = v1::RAW_DIRECTION_TO_DEVICE, from = v1::RAW_DIRECTION_FROM_DEVICE;
  const std::vector<std::tuple<Nanos, v1::RawDirection, std::string>> script = {
      {0, to, "\x03"},        {2, to, "?G"},          {3, from, std::string("?G\x03\0", 4)},
      {4, to, "?N"},          {5, from, std::string("?N\x16\0", 4)},
      {6, to, "U\x01"},       {7, from, std::string("U\0", 2)},
      {8, to, "D\x01"},       {9, from, std::string("D\0", 2)},
      {10, to, "S"}};
  std::vector<Chunk> out;
  reply_bytes = 0;
  for (const auto& [ms, dir, data] : script) {
    out.push_back({at + ms * kMs, v1::CLIP_DEVICE_CYBERGLOVE, dir, data});
    if (dir == from) reply_bytes += data.size();
  }
  return out;
}

TEST_F(ClipReplayTest, RecordsOnBothSidesOfAMidTakeReconnectAreReplayedAndOnlyItsRepliesAreNot) {
  Streams s = make_streams();
  s.glove.erase(s.glove.begin() + kLostFrom, s.glove.begin() + kLostTo);
  s.glove_bytes.erase(s.glove_bytes.begin() + kLostFrom, s.glove_bytes.begin() + kLostTo);
  const std::vector<fusion::FusedFrame> frames = reference_frames(subject_, s);
  ASSERT_GT(frames.size(), 120u);

  std::vector<Chunk> chunks;
  std::size_t reply_bytes = 0;
  const Nanos lost_at = s.glove_bytes[kLostFrom - 1].first;
  for (const Chunk& c : reconnect_exchange(lost_at + 40 * kMs, reply_bytes)) chunks.push_back(c);
  for (const auto& [t, b] : s.glove_bytes) {
    chunks.push_back({t, v1::CLIP_DEVICE_CYBERGLOVE, v1::RAW_DIRECTION_FROM_DEVICE, std::string(b.begin(), b.end())});
  }
  for (const auto& [t, b] : s.exo_bytes) {
    chunks.push_back({t, v1::CLIP_DEVICE_GYPSY, v1::RAW_DIRECTION_FROM_DEVICE, std::string(b.begin(), b.end())});
  }
  std::stable_sort(chunks.begin(), chunks.end(), [](const Chunk& a, const Chunk& b) { return a.t < b.t; });
  ASSERT_LT(lost_at + 50 * kMs, s.glove_bytes[kLostFrom].first);  // the exchange ends before records come back

  PosixFileSystem fs;
  auto w = ClipWriter::open(fs, dir(), "T01", header_for(subject_), kT0);
  ASSERT_TRUE(w);
  std::size_t next_frame = 0;
  for (const Chunk& c : chunks) {
    for (; next_frame < frames.size() && frames[next_frame].arrival_ns < c.t; ++next_frame) {
      ASSERT_TRUE((*w)->append_frame(to_clip_frame(frames[next_frame], 22), frames[next_frame].arrival_ns));
    }
    ASSERT_TRUE((*w)->append_raw(testing::raw_chunk(c.device, c.dir, c.t, c.data), c.t));
  }
  for (; next_frame < frames.size(); ++next_frame) {
    ASSERT_TRUE((*w)->append_frame(to_clip_frame(frames[next_frame], 22), frames[next_frame].arrival_ns));
  }
  auto done = (*w)->finish(v1::CLIP_STATUS_INCOMPLETE, "glove lost", kT0 + 2 * core::kNsPerSec);
  ASSERT_TRUE(done);
  auto bytes = read_whole_file(*done);
  ASSERT_TRUE(bytes);

  auto r = replay_clip(*bytes);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->glove.records, static_cast<std::uint64_t>(kGloveRecords - (kLostTo - kLostFrom)));
  EXPECT_EQ(r->glove.handshake_bytes, reply_bytes);
  EXPECT_EQ(r->glove.chunks_to, 6u);
  EXPECT_EQ(r->glove.discarded_bytes + r->glove.bad_records, 0u);
  const FrameComparison& c = r->comparison;
  EXPECT_EQ(c.stored_only + c.replayed_only, 0u);
  EXPECT_EQ(c.paired, frames.size());
  EXPECT_TRUE(c.match) << (c.first_mismatch ? c.first_mismatch->field + " at frame " +
                                                  std::to_string(c.first_mismatch->frame) : std::string());
}

}  // namespace
}  // namespace graspd::recorder
