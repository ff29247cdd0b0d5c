// Every take carries its devices' start-up exchange: the SessionRecorder keeps it from the feeds before any session
// starts and writes it right after each clip's header, marked as a copy, without making the take look longer.
#include "recorder/session.hpp"

#include <gtest/gtest.h>

#include "recorder/clip_reader.hpp"
#include "recorder/clip_replay_walk.hpp"
#include "tests/support/fixture_subject.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder {
namespace {

using namespace testing;
constexpr core::Nanos kMs = core::kNsPerMs;
constexpr auto kGlove = v1::CLIP_DEVICE_CYBERGLOVE;
constexpr auto kExo = v1::CLIP_DEVICE_GYPSY;

SessionPlan plan_of_two() {
  SessionPlan plan;
  plan.subject = graspd::testing::load_fixture_subject("S01.toml");
  plan.object = {"cup", {0.45, 0.0, 0.95}, {0.08, 0.08, 0.12}};
  plan.session_id = "S01-cup-startup";
  plan.angles_deg = {0};
  plan.attempts = 2;
  return plan;
}

// A glove start-up exchange fed as a driver produces it: commands and answers, then the device reported live.
std::vector<v1::RawChunk> glove_startup(SessionRecorder& rec, core::Nanos t0, const std::string& tag) {
  const std::vector<v1::RawChunk> ex = {
      raw_chunk(kGlove, v1::RAW_DIRECTION_TO_DEVICE, t0, "\x03"),
      raw_chunk(kGlove, v1::RAW_DIRECTION_TO_DEVICE, t0 + 50 * kMs, "?G"),
      raw_chunk(kGlove, v1::RAW_DIRECTION_FROM_DEVICE, t0 + 52 * kMs, "?G\x03" + tag),
      raw_chunk(kGlove, v1::RAW_DIRECTION_TO_DEVICE, t0 + 60 * kMs, "S"),
  };
  for (const auto& r : ex) rec.on_raw(r, r.host_ns());
  return ex;
}

void stream(SessionRecorder& rec, core::Nanos from_ns, core::Nanos to_ns) {
  for (core::Nanos t = from_ns; t < to_ns; t += 10 * kMs) {
    rec.on_raw(raw_chunk(kGlove, v1::RAW_DIRECTION_FROM_DEVICE, t, "S\x01\x02"), t);
    rec.on_raw(raw_chunk(kExo, v1::RAW_DIRECTION_FROM_DEVICE, t, "GY\x01"), t);
    fusion::FusedFrame f;
    f.t_ns = f.arrival_ns = t;
    rec.on_frame(f, t);
  }
}

ClipContents contents(const std::string& path) {
  auto data = read_whole_file(path);
  EXPECT_TRUE(data) << path;
  return data ? walk_clip(*data) : ClipContents{};
}

class SessionStartup : public ::testing::Test {
 protected:
  SessionStartup() : rec_(PosixFileSystem::instance(), nullptr) {}
  std::string dir() const { return tmp_.file("session"); }
  TempDir tmp_;
  SessionRecorder rec_;
};

TEST_F(SessionStartup, ATakeStartsWithTheMarkedStartUpAndItsTimesStayTheTakes) {
  const auto ex = glove_startup(rec_, 1000 * kMs, "a");  // long before the session: the devices start first
  rec_.on_device_state(kGlove, true, "handshake ok", 1070 * kMs);
  rec_.on_device_state(kExo, true, "frames arriving", 1080 * kMs);
  stream(rec_, 1100 * kMs, 1500 * kMs);
  ASSERT_TRUE(rec_.start(plan_of_two(), dir(), 5000 * kMs));
  stream(rec_, 5000 * kMs, 5200 * kMs);
  ASSERT_TRUE(rec_.start_trial(5200 * kMs));
  stream(rec_, 5200 * kMs, 6200 * kMs);
  ASSERT_TRUE(rec_.stop_trial(6200 * kMs));

  const ClipContents c = contents(dir() + "/S01-a00-t01.clip");
  ASSERT_TRUE(c.header && c.footer);
  ASSERT_GE(c.raw.size(), ex.size());
  for (std::size_t i = 0; i < ex.size(); ++i) {  // right after the header, in order, original host times
    EXPECT_TRUE(c.raw[i].raw.startup()) << i;
    EXPECT_EQ(c.raw[i].raw.data(), ex[i].data()) << i;
    EXPECT_EQ(c.raw[i].raw.direction(), ex[i].direction()) << i;
    EXPECT_EQ(c.raw[i].raw.host_ns(), ex[i].host_ns()) << i;
  }
  EXPECT_FALSE(c.raw[ex.size()].raw.startup());
  EXPECT_GE(c.raw[ex.size()].raw.host_ns(), 5200 * kMs);
  ASSERT_EQ(c.header->startup_size(), 1);  // the exoskeleton never wrote: no exchange for it
  EXPECT_EQ(c.header->startup(0).device(), kGlove);
  EXPECT_EQ(c.header->startup(0).chunks(), ex.size());
  EXPECT_EQ(c.header->startup(0).first_ns(), 1000 * kMs);
  EXPECT_EQ(c.header->startup(0).live_ns(), 1070 * kMs);
  EXPECT_EQ(c.header->startup(0).dropped_chunks(), 0u);

  auto data = read_whole_file(dir() + "/S01-a00-t01.clip");
  ASSERT_TRUE(data);
  const ClipScan s = scan_clip(*data);
  ASSERT_TRUE(s.complete()) << (s.first_bad ? s.first_bad->reason : "");
  EXPECT_EQ(s.footer->first_ns(), 5200 * kMs);  // the take's own span, not the start-up's
  EXPECT_EQ(s.footer->last_ns(), 6200 * kMs);
  EXPECT_EQ(s.index.first_ns(), s.footer->first_ns());  // the reader agrees (recover rebuilds with it)
  EXPECT_EQ(s.footer->startup_count(), ex.size());
  EXPECT_EQ(s.footer->raw_count(), ex.size() + 200);  // counted as the raw chunks they are
  EXPECT_EQ(s.footer->frame_count(), 100u);           // frames and their index untouched
  EXPECT_EQ(s.footer->frame_index(0).t_ns(), 5200 * kMs);
  EXPECT_EQ(s.startup[kGlove].chunks_to, 3u);
  EXPECT_EQ(s.startup[kGlove].chunks_from, 1u);
  EXPECT_EQ(s.startup[kGlove].last_ns, 1060 * kMs);
  EXPECT_EQ(rec_.manifest().trials[0].duration_ns, 1000 * kMs);
}

TEST_F(SessionStartup, ATakeOpenedWhileTheGloveReconnectsGetsTheLastWholeExchangeTheNextTheNewOne) {
  glove_startup(rec_, 1000 * kMs, "a");
  rec_.on_device_state(kGlove, true, "handshake ok", 1070 * kMs);
  ASSERT_TRUE(rec_.start(plan_of_two(), dir(), 2000 * kMs));
  rec_.on_device_state(kGlove, false, "silence", 2100 * kMs);
  glove_startup(rec_, 2200 * kMs, "b");  // the reconnect, half-way: no live report yet
  ASSERT_TRUE(rec_.start_trial(2300 * kMs));
  rec_.on_device_state(kGlove, true, "reconnected", 2400 * kMs);
  stream(rec_, 2400 * kMs, 2600 * kMs);
  ASSERT_TRUE(rec_.stop_trial(2600 * kMs));
  ASSERT_TRUE(rec_.start_trial(2700 * kMs));
  stream(rec_, 2700 * kMs, 2900 * kMs);
  ASSERT_TRUE(rec_.stop_trial(2900 * kMs));

  const ClipContents first = contents(dir() + "/S01-a00-t01.clip");
  ASSERT_GE(first.raw.size(), 4u);
  EXPECT_TRUE(first.raw[2].raw.startup());
  EXPECT_EQ(first.raw[2].raw.data(), "?G\x03" "a");
  const auto own = std::count_if(first.raw.begin(), first.raw.end(), [](const OffsetRaw& o) {
    return !o.raw.startup() && o.raw.direction() == v1::RAW_DIRECTION_TO_DEVICE;
  });
  EXPECT_EQ(own, 0);  // the half-way reconnect's commands came before the take began: not in it at all
  const ClipContents second = contents(dir() + "/S01-a00-t02.clip");
  ASSERT_GE(second.raw.size(), 4u);
  EXPECT_TRUE(second.raw[2].raw.startup());
  EXPECT_EQ(second.raw[2].raw.data(), "?G\x03" "b");
  EXPECT_EQ(second.header->startup(0).first_ns(), 2200 * kMs);
}

TEST_F(SessionStartup, WithoutAnyStartUpATakeIsWhatItWas) {
  rec_.on_device_state(kGlove, true, "streaming", 100 * kMs);  // e.g. a device that needs no commands
  ASSERT_TRUE(rec_.start(plan_of_two(), dir(), 200 * kMs));
  ASSERT_TRUE(rec_.start_trial(300 * kMs));
  stream(rec_, 300 * kMs, 500 * kMs);
  ASSERT_TRUE(rec_.stop_trial(500 * kMs));
  const ClipContents c = contents(dir() + "/S01-a00-t01.clip");
  ASSERT_TRUE(c.header);
  EXPECT_EQ(c.header->startup_size(), 0);
  EXPECT_TRUE(std::none_of(c.raw.begin(), c.raw.end(), [](const OffsetRaw& o) { return o.raw.startup(); }));
}

}  // namespace
}  // namespace graspd::recorder
