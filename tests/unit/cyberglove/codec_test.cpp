// CyberGlove codec: table-driven lexer cases (gpsd style, with a garbage_offset column) and encoder round trips.
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <string>
#include <vector>

#include "drivers/cyberglove/codec.hpp"
#include "tests/unit/cyberglove/decode_helpers.hpp"

namespace graspd::drivers::cyberglove {
namespace {

using testing::decode_all;
using testing::records_only;
using Bytes = std::vector<std::uint8_t>;

std::vector<std::uint16_t> ramp(int n, int start = 10) {
  std::vector<std::uint16_t> v;
  for (int i = 0; i < n; ++i) v.push_back(static_cast<std::uint16_t>(start + i * 7));
  return v;
}

Bytes record(const RecordFormat& f, std::vector<std::uint16_t> raw, std::optional<std::uint32_t> ticks = {},
             char error = 0, TimestampStyle style = {}) {
  Bytes out;
  RecordSpec spec;
  spec.raw = std::move(raw);
  spec.ticks = ticks;
  if (f.status) spec.status = GloveStatus{true, false, true};
  spec.error = error;
  spec.style = style;
  encode_record(out, f, spec);
  return out;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

struct LexCase {
  std::string name;
  RecordFormat format;
  std::function<Bytes()> bytes;
  std::uint64_t garbage_offset;  // offset of the first good record
  std::size_t records;
  std::uint64_t discarded;
  std::uint64_t bad;
};

const RecordFormat k22{22, false, false, false};
const RecordFormat k18ts{18, true, true, false};
const RecordFormat k22ts{22, true, false, false};

std::vector<LexCase> lex_cases() {
  const Bytes r22 = record(k22, ramp(22));
  const Bytes r18 = record(k18ts, ramp(18), 0x01020304);
  return {
      {"clean 22", k22, [=] { return cat({r22, r22}); }, 0, 2, 0, 0},
      {"clean 18 ts+status", k18ts, [=] { return cat({r18, r18}); }, 0, 2, 0, 0},
      {"leading garbage with NUL", k22, [=] { return cat({Bytes{0x11, 0x22, 0x00, 0x7f}, r22}); }, 4, 1, 4, 0},
      {"leading garbage looks like lead", k22, [=] { return cat({Bytes{'S', 'S', 0x00}, r22}); }, 3, 1, 3, 1},
      {"sensor bytes equal S and G", k22,
       [=] {
         std::vector<std::uint16_t> v(22, 'S');
         v[3] = 'G';
         return cat({record(k22, v), r22});
       },
       0, 2, 0, 0},
      {"zero sensor byte", k22,
       [=] {
         Bytes bad = r22;
         bad[5] = 0;
         return cat({bad, r22});
       },
       24, 1, 24, 1},
      {"record cut short", k22, [=] { return cat({Bytes(r22.begin(), r22.begin() + 10), r22}); }, 10, 1, 10, 1},
      {"record too long", k22,
       [=] {
         Bytes longer = r22;
         longer.insert(longer.begin() + 3, 0x44);
         return cat({longer, r22});
       },
       25, 1, 25, 1},
      {"garbage inside record", k22,
       [=] {
         Bytes g = r22;
         g.insert(g.begin() + 8, {0x99, 0x98});
         return cat({r22, g, r22});
       },
       0, 2, 26, 1},
      {"es record is two bytes longer", k22, [=] { return cat({record(k22, ramp(22), {}, 's'), r22}); }, 0, 2, 0, 0},
      {"eg record", k18ts, [=] { return cat({record(k18ts, ramp(18), 77, 'g'), r18}); }, 0, 2, 0, 0},
      {"unknown error code", k22, [=] { return cat({record(k22, ramp(22), {}, 'x'), r22}); }, 26, 1, 26, 1},
      {"flag byte 0 (no top bit, no zero byte)", k22ts,
       [=] { return record(k22ts, ramp(22), 0x01020304, 0, TimestampStyle{false, 1}); }, 0, 1, 0, 0},
      {"trailing partial", k22, [=] { return cat({r22, Bytes(r22.begin(), r22.begin() + 5)}); }, 0, 1, 5, 1},
  };
}

TEST(CybergloveLexer, TableOfStreamsFramesAndCountsAsExpected) {
  for (const auto& c : lex_cases()) {
    SCOPED_TRACE(c.name);
    for (std::size_t chunk : {0u, 1u, 3u, 17u}) {
      SCOPED_TRACE(chunk);
      Decoder dec(c.format);
      const Bytes bytes = c.bytes();
      const auto recs = records_only(decode_all(dec, bytes, chunk));
      ASSERT_EQ(recs.size(), c.records);
      EXPECT_EQ(recs.front().offset, c.garbage_offset);
      EXPECT_EQ(dec.counters().discarded_bytes, c.discarded);
      EXPECT_EQ(dec.counters().bad_records, c.bad);
      EXPECT_EQ(dec.counters().records, c.records);
      for (const auto& r : recs) {
        for (auto v : r.record.values()) EXPECT_NE(v, 0);
      }
    }
  }
}

TEST(CybergloveLexer, ErrorPairIsReportedWithTheRecordValues) {
  Decoder dec(k18ts);
  const auto recs = records_only(decode_all(dec, record(k18ts, ramp(18), 1234, 's')));
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].record.error, 's');
  EXPECT_EQ(recs[0].record.ticks, 1234u);
  EXPECT_EQ(std::vector<std::uint16_t>(recs[0].record.values().begin(), recs[0].record.values().end()), ramp(18));
}

TEST(CybergloveLexer, EachTimestampFlagBitZeroesItsByteWhateverItHolds) {
  for (unsigned bit = 0; bit < 4; ++bit) {
    for (bool top : {true, false}) {
      const std::uint32_t ticks = 0x44332211u & ~(0xFFu << (8 * bit));
      Decoder dec(k22ts);
      const auto recs = records_only(decode_all(dec, record(k22ts, ramp(22), ticks, 0, {top, 0xA5})));
      ASSERT_EQ(recs.size(), 1u);
      EXPECT_EQ(*recs[0].record.ticks, ticks) << "bit " << bit;
    }
  }
  // All four bytes zero: every flag set.
  Decoder dec(k22ts);
  const auto recs = records_only(decode_all(dec, record(k22ts, ramp(22), 0u)));
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(*recs[0].record.ticks, 0u);
}

TEST(CybergloveLexer, TicksAreLeastSignificantByteFirst) {
  Bytes b = {'S'};
  for (int i = 0; i < 22; ++i) b.push_back(9);
  b.insert(b.end(), {0x80, 0x01, 0x02, 0x03, 0x04, 0x00});
  Decoder dec(k22ts);
  const auto recs = records_only(decode_all(dec, b));
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(*recs[0].record.ticks, 0x04030201u);
}

TEST(CybergloveLexer, StatusBitsDecode) {
  RecordFormat f{18, false, true, false};
  for (int bits = 0; bits < 8; ++bits) {
    Bytes out;
    RecordSpec spec;
    spec.raw = ramp(18);
    spec.status = GloveStatus{(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0};
    encode_record(out, f, spec);
    EXPECT_EQ(out[19], 0x80 | bits);
    Decoder dec(f);
    const auto recs = records_only(decode_all(dec, out));
    ASSERT_EQ(recs.size(), 1u);
    EXPECT_EQ(recs[0].record.status->plugged, (bits & 1) != 0);
    EXPECT_EQ(recs[0].record.status->wrist_switch, (bits & 2) != 0);
    EXPECT_EQ(recs[0].record.status->light, (bits & 4) != 0);
  }
}

TEST(CybergloveLexer, WrongFormatYieldsNoRecords) {
  Decoder dec(RecordFormat{18, false, false, false});
  const Bytes bytes = cat({record(k22, ramp(22)), record(k22, ramp(22))});
  EXPECT_TRUE(records_only(decode_all(dec, bytes)).empty());
  EXPECT_EQ(dec.counters().discarded_bytes, bytes.size());
  EXPECT_GE(dec.counters().bad_records, 1u);
}

TEST(CybergloveRoundTrip, EveryOptionCombinationDecodesToWhatWasEncoded) {
  std::mt19937 rng(7);
  for (int sensors : {18, 22}) {
    for (bool ts : {false, true}) {
      for (bool st : {false, true}) {
        SCOPED_TRACE(std::to_string(sensors) + (ts ? " ts" : "") + (st ? " st" : ""));
        const RecordFormat f{sensors, ts, st, false};
        Bytes bytes;
        std::vector<RecordSpec> specs;
        for (int i = 0; i < 200; ++i) {
          RecordSpec s;
          s.kind = i % 5 == 0 ? 'G' : 'S';
          for (int k = 0; k < sensors; ++k) s.raw.push_back(static_cast<std::uint16_t>(1 + rng() % 255));
          if (ts) s.ticks = i % 3 == 0 ? (rng() & 0x00FF00FFu) : static_cast<std::uint32_t>(rng());
          if (st) s.status = GloveStatus{(i & 1) != 0, (i & 2) != 0, (i & 4) != 0};
          s.error = i % 11 == 0 ? 's' : 0;
          s.style = TimestampStyle{i % 2 == 0, static_cast<std::uint8_t>(1 + rng() % 255)};
          encode_record(bytes, f, s);
          specs.push_back(s);
        }
        Decoder dec(f);
        const auto recs = records_only(decode_all(dec, bytes, 1 + rng() % 40));
        ASSERT_EQ(recs.size(), specs.size());
        EXPECT_EQ(dec.counters().discarded_bytes, 0u);
        for (std::size_t i = 0; i < specs.size(); ++i) {
          const Record& r = recs[i].record;
          EXPECT_EQ(r.kind, specs[i].kind);
          ASSERT_EQ(r.count, sensors);
          EXPECT_TRUE(std::equal(specs[i].raw.begin(), specs[i].raw.end(), r.raw.begin()));
          EXPECT_EQ(r.ticks, specs[i].ticks);
          EXPECT_EQ(r.status.has_value(), st);
          if (st) {
            EXPECT_EQ(encode_status(*r.status), encode_status(*specs[i].status));
          }
          EXPECT_EQ(r.error, specs[i].error);
        }
      }
    }
  }
}

TEST(CybergloveReplies, QueryEchoErrorStopRestartAndInfoDecode) {
  Decoder dec;
  Bytes b;
  dec.expect_reply('?', 'T');
  encode_query_reply(b, 'T', Bytes{0x04, 0x80, 0x00, 0x01});  // value holds a 0 byte
  auto ev = decode_all(dec, b);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].reply_kind, ReplyKind::query);
  EXPECT_EQ(ev[0].value, (Bytes{0x04, 0x80, 0x00, 0x01}));

  dec.expect_reply('T');
  ev = decode_all(dec, Bytes{0x54, 0x00});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].reply_kind, ReplyKind::echo);

  dec.expect_reply('?', 'G');
  ev = decode_all(dec, Bytes{'e', 'g', 0x00});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].reply_kind, ReplyKind::error);
  EXPECT_EQ(ev[0].letter, 'g');

  dec.expect_reply(kCtrlC);
  ev = decode_all(dec, Bytes{0x03, 0x00});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].reply_kind, ReplyKind::stop);

  dec.expect_reply(kCtrlR);
  ev = decode_all(dec, Bytes{0x12, 0x0D, 0x0A, 0x00});
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].reply_kind, ReplyKind::restart);

  dec.expect_reply('?', 'i');
  b.clear();
  encode_info(b, "CyberGlove II\r\nSensors: 22\r\n");
  ev = decode_all(dec, b);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].reply_kind, ReplyKind::info);
  EXPECT_NE(std::string(ev[0].value.begin(), ev[0].value.end()).find("CyberGlove"), std::string::npos);
  EXPECT_EQ(dec.counters().discarded_bytes, 0u);
}

TEST(CybergloveReplies, RepliesAreFoundAmongStreamedRecords) {
  Decoder dec(k22);
  dec.expect_reply('?', 'S');
  Bytes b = cat({record(k22, ramp(22)), Bytes{0x03, 0x00}, Bytes{'?', 'S', 0x16, 0x00}});
  const auto ev = decode_all(dec, b, 5);
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0].kind, EventKind::record);
  EXPECT_EQ(ev[1].reply_kind, ReplyKind::stop);
  EXPECT_EQ(ev[2].reply_kind, ReplyKind::query);
  EXPECT_EQ(ev[2].value, Bytes{0x16});
}

TEST(CybergloveHires, RecordsDecodeAndResyncAfterGarbage) {
  const RecordFormat f{22, false, false, true};
  Bytes good;
  RecordSpec s;
  for (int i = 0; i < 22; ++i) s.raw.push_back(static_cast<std::uint16_t>(i == 3 ? 0x0100 : 1 + i * 180));
  s.timecode = "12:34:56:29:2";
  encode_record(good, f, s);
  ASSERT_EQ(good.size(), kHiresRecordBytes);
  Bytes cut(good.begin(), good.begin() + 30);
  const Bytes bytes = cat({Bytes{'1', '2', ':', 0x00, 0x0D, 0x0A, 0x00}, good, cut, good});
  Decoder dec(f);
  const auto recs = records_only(decode_all(dec, bytes, 7));
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].offset, 7u);
  EXPECT_EQ(recs[1].offset, 7u + 61 + 30);
  EXPECT_EQ(std::string(recs[0].record.timecode.begin(), recs[0].record.timecode.end()), "12:34:56:29:2");
  EXPECT_TRUE(std::equal(s.raw.begin(), s.raw.end(), recs[0].record.raw.begin()));
  EXPECT_EQ(dec.counters().discarded_bytes, 7u + 30);
  EXPECT_EQ(dec.counters().resyncs, 2u);
}

TEST(CybergloveTickClock, ConvertsAcrossTheWrap) {
  TickClock clock;
  const std::uint32_t before = 0xFFFFFF00u;
  const std::int64_t a = clock.to_ns(before);
  const std::int64_t b = clock.to_ns(0x00000100u);  // 0x200 ticks later
  EXPECT_EQ(b - a, TickClock::ticks_to_ns(0x200 + static_cast<std::int64_t>(before)) -
                       TickClock::ticks_to_ns(static_cast<std::int64_t>(before)));
  EXPECT_GT(b, a);
  EXPECT_EQ(clock.unwrap(0x00000200u), (std::int64_t{1} << 32) + 0x200);
  EXPECT_EQ(TickClock::ticks_to_ns(115200), 1'000'000'000);
  EXPECT_EQ(TickClock::ticks_to_ns(1152), 10'000'000);
}

TEST(CybergloveCommands, BinaryFormsAndPeriodWords) {
  EXPECT_EQ(command_period(1152, 1), (Bytes{'T', 0x04, 0x80, 0x00, 0x01}));
  EXPECT_EQ(command_mask(0x7BBB3F), (Bytes{'M', 0x3F, 0xBB, 0x7B}));
  EXPECT_EQ(period_words_for_hz(100.0), (std::pair<std::uint16_t, std::uint16_t>{1152, 1}));
  EXPECT_EQ(period_words_for_hz(10.0), (std::pair<std::uint16_t, std::uint16_t>{11520, 1}));
  EXPECT_EQ(period_words_for_hz(1.0), (std::pair<std::uint16_t, std::uint16_t>{57600, 2}));
  EXPECT_EQ(RecordFormat(18, false, false, false).record_bytes(), 20u);
  EXPECT_EQ(RecordFormat(22, false, true, false).record_bytes(), 25u);
  EXPECT_EQ(RecordFormat(18, true, true, false).record_bytes(), 26u);
}

}  // namespace
}  // namespace graspd::drivers::cyberglove
