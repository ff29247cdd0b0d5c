// Clip replay's clock fits started as warm as the recorder's (recorder/clip_replay_clock.hpp): takes recorded the
// way graspd records them, one Fuser fed both devices from long before the take (or from when the clip says the
// device went live), with jittered arrivals, drifting device clocks and a reader that stalled as the take began.
// The replay must reproduce the recorded frame times; where the clip cannot say what the recorder's fit had learnt,
// the comparison must say which frames differ in t_ns alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <tuple>

#include "drivers/cyberglove/codec.hpp"
#include "fusion/fuser.hpp"
#include "recorder/clip_frame.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/replay_fixtures.hpp"

namespace graspd::recorder {
namespace {

namespace cg = drivers::cyberglove;
using core::Nanos;
using replay_testing::ClipReplayTest;
constexpr Nanos kMs = core::kNsPerMs;
constexpr Nanos kTake = replay_testing::kT0;  // the take's start on the host clock
constexpr Nanos kGlovePeriod = 10 * kMs;     // device time
constexpr int kExoHz = 120;
constexpr Nanos kLeadNs = 5 * core::kNsPerSec;    // both devices stream from 5 s before the take
constexpr Nanos kTakeNs = 1500 * kMs;
constexpr double kGloveDrift = -150e-6, kExoDrift = 150e-6;  // host ns per device ns − 1

struct TakeOptions {
  int latency_min_us = 1000, latency_max_us = 3000;  // every arrival: sampling instant + a uniform latency
  Nanos stall_ns = 0;               // the reader stalled at the take's start: what was sampled meanwhile arrives then
  Nanos lead_extra_latency_ns = 0;  // added to every arrival before the take (a load that eased as it began)
  std::optional<Nanos> glove_live_ns;  // the glove went live then (the take's start-up summary says so)
  bool glove_opened_in_take = false;   // the glove was opened 2 ms into the take (its start-up commands are in it)
};

struct Arrival {
  Nanos t = 0;
  int kind = 0;  // 0 glove, 1 exo
  core::GloveSample glove;
  core::ExoSample exo;
  std::vector<std::uint8_t> bytes;
};

Nanos arrival_of(Nanos sampled, const TakeOptions& o, std::mt19937& rng) {
  std::uniform_int_distribution<int> latency_us(o.latency_min_us, o.latency_max_us);
  Nanos t = sampled + latency_us(rng) * core::kNsPerUs;
  if (sampled < kTake) t += o.lead_extra_latency_ns;
  if (sampled >= kTake && sampled < kTake + o.stall_ns) t = std::max(t, kTake + o.stall_ns);
  return t;
}

core::GloveSample glove_record(int i, Nanos arrival, std::vector<std::uint8_t>& bytes) {
  const Nanos device = core::kNsPerSec + i * kGlovePeriod;
  std::vector<std::uint16_t> raw;
  for (int k = 0; k < 22; ++k) raw.push_back(static_cast<std::uint16_t>(110 + 60 * std::sin(0.05 * i + k)));
  return replay_testing::glove_record_of(raw, static_cast<std::uint32_t>(device * core::kGloveTickHz / core::kNsPerSec), arrival,
                         bytes);
}

// Every record and frame both devices sent, in arrival order, from when each started streaming.
std::vector<Arrival> arrivals(const TakeOptions& o) {
  std::mt19937 rng(23);
  std::vector<Arrival> out;
  Nanos glove_from = kTake - kLeadNs;
  if (o.glove_live_ns) glove_from = *o.glove_live_ns + 10 * kMs;  // the first record a period after going live
  if (o.glove_opened_in_take) glove_from = kTake + 12 * kMs;
  const Nanos start = kTake - kLeadNs;
  for (int i = 0;; ++i) {
    const Nanos sampled = start + static_cast<Nanos>(std::llround(i * kGlovePeriod * (1.0 + kGloveDrift)));
    if (sampled >= kTake + kTakeNs) break;
    if (sampled < glove_from) continue;
    Arrival a;
    a.t = arrival_of(sampled, o, rng);
    a.glove = glove_record(i, a.t, a.bytes);
    out.push_back(std::move(a));
  }
  for (int i = 0;; ++i) {
    const Nanos sampled = start + static_cast<Nanos>(std::llround(i * (1e9 / kExoHz) * (1.0 + kExoDrift)));
    if (sampled >= kTake + kTakeNs) break;
    Arrival a;
    a.kind = 1;
    a.t = arrival_of(sampled, o, rng);
    a.exo = replay_testing::exo_frame(i, a.t, a.bytes);
    out.push_back(std::move(a));
  }
  std::stable_sort(out.begin(), out.end(), [](const Arrival& a, const Arrival& b) { return a.t < b.t; });
  return out;
}

v1::ClipHeader take_header(const core::Subject& subject, const TakeOptions& o) {
  v1::ClipHeader h = replay_testing::header_for(subject);
  if (o.glove_live_ns) {
    v1::ClipStartup* s = h.add_startup();
    s->set_device(v1::CLIP_DEVICE_CYBERGLOVE);
    s->set_chunks(1);
    s->set_bytes(1);
    s->set_first_ns(*o.glove_live_ns - kMs);
    s->set_live_ns(*o.glove_live_ns);
  }
  return h;
}

// The take as graspd writes it: one Fuser fed everything in arrival order; the clip keeps the bytes that arrived
// from the take's start (the exoskeleton's from 30 ms before) and the frames of the glove samples among them.
std::vector<std::uint8_t> record_take(const std::string& dir, const core::Subject& subject, const TakeOptions& o) {
  fusion::FuserOptions fo;
  fo.max_delay_ns = 40 * kMs;
  auto fuser = fusion::Fuser::create(subject, fo);
  EXPECT_TRUE(fuser);
  PosixFileSystem fs;
  auto w = ClipWriter::open(fs, dir, "T01", take_header(subject, o), kTake);
  EXPECT_TRUE(w);
  const auto raw = [&](v1::ClipDevice device, v1::RawDirection dir_, Nanos t, const std::string& data, bool startup) {
    v1::RawChunk r = testing::raw_chunk(device, dir_, t, data);
    r.set_startup(startup);
    EXPECT_TRUE((*w)->append_raw(r, std::max(t, kTake)));
  };
  if (o.glove_live_ns) raw(v1::CLIP_DEVICE_CYBERGLOVE, v1::RAW_DIRECTION_TO_DEVICE, *o.glove_live_ns - kMs, "S", true);
  if (o.glove_opened_in_take) raw(v1::CLIP_DEVICE_CYBERGLOVE, v1::RAW_DIRECTION_TO_DEVICE, kTake + 2 * kMs, "S", false);
  std::vector<fusion::FusedFrame> ready;
  for (const Arrival& a : arrivals(o)) {
    a.kind == 0 ? fuser->add_glove(a.glove) : fuser->add_exo(a.exo);
    const bool kept = a.t >= kTake - (a.kind == 1 ? 30 * kMs : 0);
    if (kept) {
      raw(a.kind == 0 ? v1::CLIP_DEVICE_CYBERGLOVE : v1::CLIP_DEVICE_GYPSY, v1::RAW_DIRECTION_FROM_DEVICE, a.t,
          std::string(a.bytes.begin(), a.bytes.end()), false);
    }
    ready.clear();
    fuser->poll(a.t, ready);
    for (const fusion::FusedFrame& f : ready) {
      if (f.arrival_ns >= kTake) {
        EXPECT_TRUE((*w)->append_frame(to_clip_frame(f, 22), a.t));
      }
    }
  }
  const Nanos end = kTake + kTakeNs + 100 * kMs;
  ready.clear();
  fuser->flush(ready);
  for (const fusion::FusedFrame& f : ready) EXPECT_TRUE((*w)->append_frame(to_clip_frame(f, 22), end));
  auto done = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", end);
  EXPECT_TRUE(done);
  auto bytes = read_whole_file(*done);
  EXPECT_TRUE(bytes);
  return bytes ? *bytes : std::vector<std::uint8_t>{};
}

const FieldDelta& field(const FrameComparison& c, const std::string& name) {
  for (const FieldDelta& f : c.fields) {
    if (f.field == name) return f;
  }
  throw std::runtime_error("no field " + name);
}

std::string mismatch_text(const FrameComparison& c) {
  if (!c.first_mismatch) return "none";
  return c.first_mismatch->field + " at frame " + std::to_string(c.first_mismatch->frame) + ": " +
         std::to_string(c.first_mismatch->delta);
}

// The angles and cf are the bytes' alone, and every stored frame pairs with its own: what all cases share.
void expect_same_frames(const ClipReplay& r) {
  const FrameComparison& c = r.comparison;
  EXPECT_GT(c.paired, 140u);
  EXPECT_EQ(c.unpaired_inside, 0u);
  EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << "frame " << field(c, "hand_rad").at_frame;
  EXPECT_EQ(field(c, "cf").max_abs, 0.0);
}

TEST_F(ClipReplayTest, ATakeRecordedUnderLoadReplaysWithTheRecordedFrameTimes) {
  TakeOptions o;
  o.latency_max_us = 6000;  // a loaded host: 1-6 ms from sampling to the read
  o.stall_ns = 25 * kMs;    // and the reader stalled 25 ms as the take began
  auto r = replay_clip(record_take(dir(), subject_, o));
  ASSERT_TRUE(r) << r.error().message;
  expect_same_frames(*r);
  const FrameComparison& c = r->comparison;
  EXPECT_TRUE(c.match) << mismatch_text(c);
  EXPECT_LT(field(c, "t_ns").max_abs, 1.0 * kMs) << "frame " << field(c, "t_ns").at_frame;
  EXPECT_EQ(r->clocks.glove.prior_observations, kWarmPriorObservations) << r->clocks.glove.why;
  EXPECT_EQ(r->clocks.exo.prior_observations, kWarmPriorObservations) << r->clocks.exo.why;
  EXPECT_EQ(r->clocks.glove.segment_observations, r->glove.records);
  EXPECT_EQ(r->fuser_stats.glove_samples, r->glove.records);  // the prior observations are not counted
  EXPECT_EQ(r->fuser_stats.frames, r->frames.size());

  // What the replay did before: its fits started cold at the take's late first arrivals.
  ReplayOptions cold;
  cold.warm_clocks = false;
  std::filesystem::create_directories(dir() + "/cold");
  auto before = replay_clip(record_take(dir() + "/cold", subject_, o), cold);
  ASSERT_TRUE(before) << before.error().message;
  EXPECT_GT(field(before->comparison, "t_ns").max_abs, 5.0 * kMs);
  EXPECT_FALSE(before->comparison.match);
  EXPECT_TRUE(before->comparison.only_t_ns) << mismatch_text(before->comparison);
}

TEST_F(ClipReplayTest, AGloveLiveForJustAFewRecordsBeforeTheTakeIsWarmedByThatMany) {
  TakeOptions o;
  o.stall_ns = 25 * kMs;
  o.glove_live_ns = kTake - 200 * kMs;  // the recorder's glove fit had about 19 records before the take
  auto r = replay_clip(record_take(dir(), subject_, o));
  ASSERT_TRUE(r) << r.error().message;
  expect_same_frames(*r);
  EXPECT_GE(r->clocks.glove.prior_observations, 18u) << r->clocks.glove.why;
  EXPECT_LE(r->clocks.glove.prior_observations, 20u) << r->clocks.glove.why;
  EXPECT_TRUE(r->comparison.match) << mismatch_text(r->comparison);
  EXPECT_LT(field(r->comparison, "t_ns").max_abs, 2.0 * kMs);
}

TEST_F(ClipReplayTest, AGloveOpenedInsideTheTakeIsReplayedColdAsTheRecorderFittedIt) {
  TakeOptions o;
  o.stall_ns = 25 * kMs;
  o.glove_opened_in_take = true;  // its first record, 10 ms after the stream command, arrives in the stall
  auto r = replay_clip(record_take(dir(), subject_, o));
  ASSERT_TRUE(r) << r.error().message;
  expect_same_frames(*r);
  EXPECT_EQ(r->clocks.glove.prior_observations, 0u) << r->clocks.glove.why;
  EXPECT_EQ(r->clocks.exo.prior_observations, kWarmPriorObservations) << r->clocks.exo.why;
  EXPECT_TRUE(r->comparison.match) << mismatch_text(r->comparison);
  EXPECT_EQ(field(r->comparison, "t_ns").max_abs, 0.0);  // both fits of the glove began at the same sample
}

TEST_F(ClipReplayTest, FramesWhoseRecordedTimeTheClipCannotExplainAreReportedAsDifferingInTimeAlone) {
  TakeOptions o;
  o.lead_extra_latency_ns = 6 * kMs;  // before the take every arrival was 6 ms later: the recorder's fits knew it
  auto r = replay_clip(record_take(dir(), subject_, o));
  ASSERT_TRUE(r) << r.error().message;
  expect_same_frames(*r);
  const FrameComparison& c = r->comparison;
  EXPECT_FALSE(c.match);
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->field, "t_ns");
  EXPECT_TRUE(c.only_t_ns) << mismatch_text(c) << "; stale " << c.stale_mismatches << ", unpaired "
                           << c.unpaired_inside << ", fingertips " << field(c, "fingertips").max_abs;
  EXPECT_GE(c.t_ns_only, 10u);
  EXPECT_EQ(c.t_ns_only_first, c.first_mismatch->frame);
  EXPECT_GT(c.t_ns_only_last, c.t_ns_only_first);
  EXPECT_GT(c.t_ns_only_max, 4.0 * kMs);  // out of tolerance, by no more than the offset the clip cannot show
  EXPECT_LE(c.t_ns_only_max, 6.0 * kMs);

  // A changed convergence factor in one of those frames makes it more than a time difference.
  std::vector<v1::ClipFrame> changed = r->contents.frames;
  changed[c.t_ns_only_first].set_cf(changed[c.t_ns_only_first].cf() + 0.1);
  const FrameComparison d = compare_frames(changed, r->frames, ReplayTolerance{});
  EXPECT_FALSE(d.only_t_ns);
  EXPECT_EQ(d.t_ns_only + 1, c.t_ns_only);
  EXPECT_EQ(d.first_mismatch->frame, c.t_ns_only_first);
}

TEST(ClipReplayClock, TheLineIsTheFirstSegmentsAndItsPriorsLieOnItBeforeTheFirstSample) {
  std::vector<ClockObservation> obs;
  for (int i = 0; i < 300; ++i) {  // host = 2 s + 1.0001 × device, + 0 / 1 ms of alternating latency
    const Nanos device = i * kGlovePeriod;
    obs.push_back({device, 2 * core::kNsPerSec + device + device / 10'000 + (i % 2) * kMs});
  }
  for (int i = 0; i < 50; ++i) obs.push_back({i * kGlovePeriod, 9 * core::kNsPerSec + i * kGlovePeriod});  // a reset
  const SegmentLine line(obs, fusion::ClockOptions{});
  EXPECT_EQ(line.segment_observations(), 300u);
  EXPECT_NEAR(static_cast<double>(line.host_at(0)), 2e9 + 0.5e6, 0.1e6);
  EXPECT_NEAR(static_cast<double>(line.host_at(-core::kNsPerSec)), 2e9 - 1.0001e9 + 0.5e6, 0.1e6);
  EXPECT_EQ(median_period_ns(obs), kGlovePeriod);
  const auto priors = line.priors(0, 20, kGlovePeriod);
  ASSERT_EQ(priors.size(), 20u);
  EXPECT_EQ(priors.back().device_ns, -kGlovePeriod);
  EXPECT_EQ(priors.front().device_ns, -20 * kGlovePeriod);
  for (const ClockObservation& p : priors) EXPECT_EQ(p.host_ns, line.host_at(p.device_ns));
}

}  // namespace
}  // namespace graspd::recorder
