// Table-driven tests of the Gypsy serial frame codec: round trips, resync after garbage / CRC failure / cut frames,
// sync bytes inside data, counter gaps and wrap, and independence from how the input is split.
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "drivers/gypsy/codec.hpp"

namespace graspd::drivers::gypsy {
namespace {

using Bytes = std::vector<std::uint8_t>;

Frame make_frame(std::uint16_t counter, int channels, bool gyro = false, std::uint8_t flags = 0) {
  Frame f;
  f.counter = counter;
  f.flags = flags;
  f.channel_count = static_cast<std::uint8_t>(channels);
  for (int i = 0; i < channels; ++i) f.channels[i] = static_cast<std::uint16_t>((counter * 37 + i * 911) % 4096);
  f.gyro_present = gyro;
  if (gyro) f.gyro_centi_dps = {static_cast<std::int16_t>(-1200 + counter), 345, -32768};
  return f;
}

void append(Bytes& out, const Bytes& more) { out.insert(out.end(), more.begin(), more.end()); }

struct Decoded {
  std::vector<Frame> frames;
  std::vector<std::uint32_t> lost;
  SerialStats stats;
  CounterTracker counters;
};

// Feeds `stream` in chunks of `chunk` bytes (0 = all at once), then finish().
Decoded decode(const Bytes& stream, std::size_t chunk = 0) {
  SerialDecoder dec;
  Decoded d;
  const std::size_t step = chunk == 0 ? stream.size() : chunk;
  for (std::size_t i = 0; i < stream.size(); i += step) {
    const std::size_t n = std::min(step, stream.size() - i);
    dec.feed(std::span<const std::uint8_t>(stream.data() + i, n), [&](const Frame& f, std::uint32_t lost) {
      d.frames.push_back(f);
      d.lost.push_back(lost);
    });
  }
  dec.finish();
  d.stats = dec.stats();
  d.counters = dec.counters();
  return d;
}

TEST(GypsyCrc, MatchesTheCcittFalseCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16_ccitt_false({reinterpret_cast<const std::uint8_t*>(check.data()), check.size()}), 0x29B1);
}

TEST(GypsySerialEncode, LaysOutTheFrameAsTheProtocolPageSays) {
  Frame f = make_frame(0x1234, 2, false, kFlagLeftHeel | kFlagRightBall);
  f.channels[0] = 0x0ABC;
  f.channels[1] = 0x0001;
  const Bytes b = encode_serial(f);
  ASSERT_EQ(b.size(), serial_frame_size(2, false));
  const Bytes head = {0x47, 0x59, 0x01, 0x02, 0x34, 0x12, 0x09, 0xBC, 0x0A, 0x01, 0x00};
  EXPECT_EQ(Bytes(b.begin(), b.begin() + 11), head);
  const std::uint16_t crc = crc16_ccitt_false({b.data() + 2, b.size() - 4});
  EXPECT_EQ(b[b.size() - 2], crc >> 8);
  EXPECT_EQ(b[b.size() - 1], crc & 0xFF);
}

TEST(GypsySerialEncode, RefusesChannelCountsOutsideOneToFortyEight) {
  Frame f = make_frame(1, 1);
  f.channel_count = 0;
  EXPECT_TRUE(encode_serial(f).empty());
  f.channel_count = 49;
  EXPECT_TRUE(encode_serial(f).empty());
}

TEST(GypsySerialEncode, DefaultUpperBodyFrameIsFortyFiveBytes) { EXPECT_EQ(serial_frame_size(18, false), 45u); }

TEST(GypsySerialDecode, RoundTripsEveryChannelCountWithAndWithoutGyro) {
  for (int n = 1; n <= kMaxChannels; ++n) {
    for (bool gyro : {false, true}) {
      const Frame f = make_frame(static_cast<std::uint16_t>(n * 100), n, gyro, 0x0F);
      const Decoded d = decode(encode_serial(f));
      ASSERT_EQ(d.frames.size(), 1u) << n << " channels, gyro " << gyro;
      Frame want = f;
      want.flags = gyro ? (0x0F | kFlagGyro) : 0x0F;
      EXPECT_EQ(d.frames[0], want);
      EXPECT_EQ(d.stats.discarded_bytes, 0u);
    }
  }
}

struct SerialCase {
  std::string name;
  std::function<Bytes()> stream;
  std::vector<std::uint16_t> counters;  // frames expected, by counter
  std::uint64_t discarded_bytes;
  std::uint64_t bad_frames;
  std::uint64_t gaps;
  std::uint64_t lost_frames;
};

Bytes frames(std::initializer_list<std::uint16_t> counters, int channels = 7) {
  Bytes out;
  for (auto c : counters) append(out, encode_serial(make_frame(c, channels)));
  return out;
}

const Bytes kGarbage = {0x00, 0x11, 0xFF, 0x47, 0x47, 0x12, 0x59};  // contains lone sync bytes, no "GY"

std::vector<SerialCase> serial_cases() {
  static const std::size_t f7 = serial_frame_size(7, false);
  std::vector<SerialCase> cases = {
      {"clean", [] { return frames({0, 1, 2, 3}); }, {0, 1, 2, 3}, 0, 0, 0, 0},
      {"empty", [] { return Bytes{}; }, {}, 0, 0, 0, 0},
      {"counter_gap", [] { return frames({10, 11, 14, 15}); }, {10, 11, 14, 15}, 0, 0, 1, 2},
      {"counter_wrap_is_not_a_gap", [] { return frames({65534, 65535, 0, 1}); }, {65534, 65535, 0, 1}, 0, 0, 0, 0},
      {"counter_repeat_is_a_gap_without_loss", [] { return frames({5, 6, 6, 7}); }, {5, 6, 6, 7}, 0, 0, 1, 0},
      {"crc_failure",
       [] {
         Bytes b = frames({0, 1, 2});
         b[serial_frame_size(7, false) + 9] ^= 0x40;  // a channel byte of frame 1
         return b;
       },
       {0, 2}, f7, 1, 1, 1},
      {"crc_byte_itself_wrong",
       [] {
         Bytes b = frames({0, 1});
         b.back() ^= 0x01;
         return b;
       },
       {0}, f7, 1, 0, 0},
      {"cut_frame_then_good",
       [] {
         Bytes b = frames({0});
         Bytes cut = encode_serial(make_frame(1, 7));
         cut.resize(10);
         append(b, cut);
         append(b, frames({2}));
         return b;
       },
       {0, 2}, 10, 1, 1, 1},
      {"cut_frame_at_end_is_truncated",
       [] {
         Bytes b = frames({0});
         Bytes cut = encode_serial(make_frame(1, 7));
         cut.resize(5);
         append(b, cut);
         return b;
       },
       {0}, 5, 1, 0, 0},
      {"unknown_version",
       [] {
         Bytes b = frames({0, 1, 2});
         b[f7 + 2] = 2;
         return b;
       },
       {0, 2}, f7, 1, 1, 1},
      {"count_zero",
       [] {
         Bytes b = frames({0, 1});
         b[f7 + 3] = 0;
         return b;
       },
       {0}, f7, 1, 0, 0},
      {"count_over_48",
       [] {
         Bytes b = frames({0, 1});
         b[f7 + 3] = 49;
         return b;
       },
       {0}, f7, 1, 0, 0},
      {"lone_sync_bytes_at_end", [] { Bytes b = frames({0}); b.push_back(0x47); return b; }, {0}, 1, 0, 0, 0},
  };
  // garbage_offset column: the same garbage before frame i of a clean stream.
  for (std::size_t at = 0; at <= 3; ++at) {
    cases.push_back({"garbage_before_frame_" + std::to_string(at),
                     [at] {
                       Bytes b;
                       for (std::uint16_t c = 0; c < 3; ++c) {
                         if (c == at) append(b, kGarbage);
                         append(b, frames({c}));
                       }
                       if (at == 3) append(b, kGarbage);
                       return b;
                     },
                     {0, 1, 2}, kGarbage.size(), 0, 0, 0});
  }
  return cases;
}

TEST(GypsySerialDecode, TableOfStreamsGivesTheExpectedFramesAndCounts) {
  for (const SerialCase& c : serial_cases()) {
    const Bytes stream = c.stream();
    for (std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{64}}) {
      SCOPED_TRACE(c.name + " chunk " + std::to_string(chunk));
      const Decoded d = decode(stream, chunk);
      std::vector<std::uint16_t> got;
      for (const Frame& f : d.frames) got.push_back(f.counter);
      EXPECT_EQ(got, c.counters);
      for (const Frame& f : d.frames) EXPECT_EQ(f, make_frame(f.counter, 7));
      EXPECT_EQ(d.stats.frames, c.counters.size());
      EXPECT_EQ(d.stats.discarded_bytes, c.discarded_bytes);
      EXPECT_EQ(d.stats.bad_frames, c.bad_frames);
      EXPECT_EQ(d.counters.gaps, c.gaps);
      EXPECT_EQ(d.counters.lost_frames, c.lost_frames);
    }
  }
}

TEST(GypsySerialDecode, EveryInputByteIsEitherInAGoodFrameOrDiscarded) {
  for (const SerialCase& c : serial_cases()) {
    const Bytes stream = c.stream();
    const Decoded d = decode(stream, 5);
    std::size_t in_frames = 0;
    for (const Frame& f : d.frames) in_frames += serial_frame_size(f.channel_count, f.gyro_present);
    EXPECT_EQ(in_frames + d.stats.discarded_bytes, stream.size()) << c.name;
  }
}

TEST(GypsySerialDecode, SyncBytesInsideChannelDataDoNotSplitTheFrame) {
  Frame f = make_frame(7, 4);
  f.channels[1] = 0x5947;  // "G" "Y" little-endian
  f.channels[2] = 0x0147;  // "G" then version 1
  Bytes b = encode_serial(f);
  append(b, encode_serial(make_frame(8, 4)));
  const Decoded d = decode(b, 1);
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.frames[0], f);
  EXPECT_EQ(d.stats.discarded_bytes, 0u);
  EXPECT_EQ(d.stats.bad_frames, 0u);
}

TEST(GypsySerialDecode, AFrameHiddenInsideARejectedFrameIsFoundByHuntingFromTheByteAfterTheSync) {
  // A 12-channel frame whose data holds a whole 1-channel frame; the outer CRC is broken.
  const Bytes inner = encode_serial(make_frame(500, 1));
  Frame outer = make_frame(499, 12);
  Bytes b = encode_serial(outer);
  std::copy(inner.begin(), inner.end(), b.begin() + kHeaderBytes + 2);
  b[b.size() - 1] ^= 0xFF;  // (the CRC would not match anyway; make sure)
  const Decoded d = decode(b);
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ(d.frames[0].counter, 500);
  EXPECT_EQ(d.frames[0].channel_count, 1);
  EXPECT_GE(d.stats.bad_frames, 1u);
  EXPECT_EQ(d.stats.discarded_bytes, b.size() - inner.size());
}

TEST(GypsySerialDecode, ReportsFramesLostBeforeEachFrame) {
  const Decoded d = decode(frames({100, 101, 105, 106}));
  EXPECT_EQ(d.lost, (std::vector<std::uint32_t>{0, 0, 3, 0}));
}

TEST(GypsySerialDecode, GyroValuesKeepTheirSign) {
  const Decoded d = decode(encode_serial(make_frame(3, 2, true)));
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_TRUE(d.frames[0].gyro_present);
  EXPECT_EQ(d.frames[0].gyro_centi_dps, (std::array<std::int16_t, 3>{-1197, 345, -32768}));
}

TEST(GypsySerialDecode, ResetStreamForgetsBytesButKeepsTheCounterForGaps) {
  SerialDecoder dec;
  Bytes first = frames({1});
  const Bytes half(first.begin(), first.begin() + 6);
  int n = 0;
  dec.feed(frames({0}), [&](const Frame&, std::uint32_t) { ++n; });
  dec.feed(half, [&](const Frame&, std::uint32_t) { ++n; });
  EXPECT_EQ(dec.buffered(), 6u);
  dec.reset_stream();
  EXPECT_EQ(dec.buffered(), 0u);
  std::uint32_t lost = 0;
  dec.feed(frames({3}), [&](const Frame&, std::uint32_t l) { ++n; lost = l; });
  EXPECT_EQ(n, 2);
  EXPECT_EQ(lost, 2u);
  EXPECT_EQ(dec.stats().discarded_bytes, 0u);
}

}  // namespace
}  // namespace graspd::drivers::gypsy
