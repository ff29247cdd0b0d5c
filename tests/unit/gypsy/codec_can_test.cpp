// Table-driven tests of the Gypsy CAN frame set: encoding, reassembly in and out of order, missing, duplicate and
// orphan groups, foreign ids, a configurable base id and channel counts that do not fill the last group.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "drivers/gypsy/codec.hpp"

namespace graspd::drivers::gypsy {
namespace {

using Records = std::vector<CanRecord>;

Frame make_frame(std::uint16_t counter, int channels, std::uint8_t flags = 0) {
  Frame f;
  f.counter = counter;
  f.flags = flags;
  f.channel_count = static_cast<std::uint8_t>(channels);
  for (int i = 0; i < channels; ++i) f.channels[i] = static_cast<std::uint16_t>((counter * 53 + i * 389) % 4096);
  return f;
}

Records set_of(std::uint16_t counter, int channels = 7, std::uint32_t base = kDefaultCanBaseId) {
  return encode_can(make_frame(counter, channels, static_cast<std::uint8_t>(counter & 0x0F)), base);
}

void append(Records& out, const Records& more) { out.insert(out.end(), more.begin(), more.end()); }

struct Reassembled {
  std::vector<Frame> frames;
  CanStats stats;
  CounterTracker counters;
};

Reassembled reassemble(const Records& recs, CanConfig config) {
  CanReassembler r(config);
  Reassembled out;
  Frame f;
  for (const CanRecord& rec : recs) {
    if (r.feed(rec, f).frame) out.frames.push_back(f);
  }
  r.finish();
  out.stats = r.stats();
  out.counters = r.counters();
  return out;
}

TEST(GypsyCanEncode, SyncCarriesCounterAndFlagsThenGroupsOfFourChannels) {
  Frame f = make_frame(0xBEEF, 6, 0x05);
  const Records recs = encode_can(f, 0x300);
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(recs[0].id, 0x300u);
  EXPECT_EQ(recs[0].dlc, 3);
  EXPECT_EQ(recs[0].data[0], 0xEF);
  EXPECT_EQ(recs[0].data[1], 0xBE);
  EXPECT_EQ(recs[0].data[2], 0x05);
  EXPECT_EQ(recs[1].id, 0x301u);
  EXPECT_EQ(recs[2].id, 0x302u);
  EXPECT_EQ(recs[2].dlc, 8);
  EXPECT_EQ(recs[2].data[0], f.channels[4] & 0xFF);
  EXPECT_EQ(recs[2].data[3], f.channels[5] >> 8);
  EXPECT_EQ(recs[2].data[4], 0);  // unused slots of the last group
  EXPECT_EQ(recs[2].data[7], 0);
}

TEST(GypsyCanEncode, FortyEightChannelsUseTwelveGroups) {
  EXPECT_EQ(encode_can(make_frame(1, 48), 0x300).size(), 13u);
  EXPECT_TRUE(encode_can(make_frame(1, 49), 0x300).empty());
}

struct CanCase {
  std::string name;
  int channels;
  std::function<Records()> records;
  std::vector<std::uint16_t> counters;
  std::uint64_t bad_frames;
  std::uint64_t missing_groups;
  std::uint64_t duplicate_groups;
  std::uint64_t orphan_groups;
  std::uint64_t gaps;
};

std::vector<CanCase> can_cases() {
  return {
      {"in_order", 7, [] { Records r = set_of(0); append(r, set_of(1)); return r; }, {0, 1}, 0, 0, 0, 0, 0},
      {"out_of_order_groups", 7,
       [] {
         Records r = set_of(4);
         std::swap(r[1], r[2]);
         return r;
       },
       {4}, 0, 0, 0, 0, 0},
      {"group_missing_dropped_at_next_sync", 7,
       [] {
         Records r = set_of(0);
         Records b = set_of(1);
         b.erase(b.begin() + 2);
         append(r, b);
         append(r, set_of(2));
         return r;
       },
       {0, 2}, 1, 1, 0, 0, 1},
      {"group_missing_in_last_frame_dropped_at_end", 7,
       [] {
         Records r = set_of(0);
         Records b = set_of(1);
         b.pop_back();
         append(r, b);
         return r;
       },
       {0}, 1, 1, 0, 0, 0},
      {"sync_missing_makes_groups_orphans", 7,
       [] {
         Records r = set_of(0);
         Records b = set_of(1);
         b.erase(b.begin());
         append(r, b);
         append(r, set_of(2));
         return r;
       },
       {0, 2}, 0, 0, 0, 2, 1},
      {"identical_duplicate_group_is_ignored", 7,
       [] {
         Records r = set_of(9);
         r.insert(r.begin() + 2, r[1]);
         return r;
       },
       {9}, 0, 0, 1, 0, 0},
      {"conflicting_duplicate_group_drops_the_frame", 7,
       [] {
         Records r = set_of(9);
         CanRecord other = r[1];
         other.data[0] ^= 0x01;
         r.insert(r.begin() + 2, other);
         append(r, set_of(10));
         return r;
       },
       {10}, 1, 1, 1, 1, 0},
      {"foreign_ids_are_ignored", 7,
       [] {
         Records r = set_of(0);
         CanRecord foreign;
         foreign.id = 0x123;
         foreign.dlc = 8;
         r.insert(r.begin() + 1, foreign);
         foreign.id = 0x300;
         foreign.extended = true;
         r.insert(r.begin() + 1, foreign);
         return r;
       },
       {0}, 0, 0, 0, 0, 0},
      {"counter_wrap_is_not_a_gap", 5, [] { Records r = set_of(65535, 5); append(r, set_of(0, 5)); return r; },
       {65535, 0}, 0, 0, 0, 0, 0},
      {"group_beyond_the_channel_count_is_an_orphan", 4,
       [] {
         Records r = set_of(3, 4);
         CanRecord extra = r[1];
         extra.id = 0x302;
         r.push_back(extra);
         return r;
       },
       {3}, 0, 0, 0, 1, 0},
  };
}

TEST(GypsyCanReassembler, TableOfFrameSetsGivesTheExpectedFramesAndCounts) {
  for (const CanCase& c : can_cases()) {
    SCOPED_TRACE(c.name);
    const Reassembled r = reassemble(c.records(), CanConfig{kDefaultCanBaseId, c.channels});
    std::vector<std::uint16_t> got;
    for (const Frame& f : r.frames) got.push_back(f.counter);
    EXPECT_EQ(got, c.counters);
    for (const Frame& f : r.frames) {
      EXPECT_EQ(f, make_frame(f.counter, c.channels, static_cast<std::uint8_t>(f.counter & 0x0F)));
    }
    EXPECT_EQ(r.stats.frames, c.counters.size());
    EXPECT_EQ(r.stats.bad_frames, c.bad_frames);
    EXPECT_EQ(r.stats.missing_groups, c.missing_groups);
    EXPECT_EQ(r.stats.duplicate_groups, c.duplicate_groups);
    EXPECT_EQ(r.stats.orphan_groups, c.orphan_groups);
    EXPECT_EQ(r.counters.gaps, c.gaps);
  }
}

TEST(GypsyCanReassembler, BaseIdIsConfigurable) {
  Records r = set_of(1, 7, 0x500);
  append(r, set_of(2, 7, kDefaultCanBaseId));  // another device on the default ids
  const Reassembled got = reassemble(r, CanConfig{0x500, 7});
  ASSERT_EQ(got.frames.size(), 1u);
  EXPECT_EQ(got.frames[0].counter, 1);
  EXPECT_EQ(got.stats.foreign, 3u);
}

TEST(GypsyCanReassembler, AFrameCompletesOnItsLastGroupWithoutWaitingForTheNextSync) {
  CanReassembler r(CanConfig{kDefaultCanBaseId, 18});
  const Records recs = set_of(77, 18);
  Frame f;
  for (std::size_t i = 0; i + 1 < recs.size(); ++i) EXPECT_FALSE(r.feed(recs[i], f).frame);
  EXPECT_TRUE(r.feed(recs.back(), f).frame);
  EXPECT_EQ(f.counter, 77);
  EXPECT_FALSE(f.gyro_present);
}

TEST(GypsyCanReassembler, ShortGroupIsMalformedAndLeavesTheFrameIncomplete) {
  Records r = set_of(1, 8);
  r[2].dlc = 6;  // needs 8 bytes for channels 4..7
  const Reassembled got = reassemble(r, CanConfig{kDefaultCanBaseId, 8});
  EXPECT_TRUE(got.frames.empty());
  EXPECT_EQ(got.stats.malformed, 1u);
  EXPECT_EQ(got.stats.bad_frames, 1u);
  EXPECT_EQ(got.stats.missing_groups, 1u);
}

TEST(GypsyCanReassembler, ReportsLostFramesOnACounterJump) {
  CanReassembler r(CanConfig{kDefaultCanBaseId, 4});
  Frame f;
  std::vector<std::uint32_t> lost;
  for (std::uint16_t c : {20, 21, 25}) {
    for (const CanRecord& rec : set_of(c, 4)) {
      const auto s = r.feed(rec, f);
      if (s.frame) lost.push_back(s.lost_before);
    }
  }
  EXPECT_EQ(lost, (std::vector<std::uint32_t>{0, 0, 3}));
}

}  // namespace
}  // namespace graspd::drivers::gypsy
