// Clip replay's pairing of stored and re-fused frames under a loaded host's arrival jitter: a glove record that
// arrived late (and its neighbour early), or a replay whose cold device clock puts its first frames more than half a
// period away from the recorder's warm one, must still compare each frame with the frame of the same glove sample;
// and a really different frame (a changed angle, a dropped frame) must still be reported with its index and field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <tuple>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/codec.hpp"
#include "recorder/clip_frame.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"
#include "tests/unit/recorder/replay_fixtures.hpp"

namespace graspd::recorder {
namespace {

using core::Nanos;
using replay_testing::ClipReplayTest;
constexpr Nanos kMs = core::kNsPerMs;
constexpr Nanos kPeriod = 10 * kMs;  // the glove's 100 Hz

// ---- compare_frames on frames made here: every frame's hand and cf differ from its neighbours' ----

std::vector<fusion::FusedFrame> distinct_frames(std::size_t n) {
  std::vector<fusion::FusedFrame> f(n);
  for (std::size_t i = 0; i < n; ++i) {
    f[i].t_ns = 1'000 * core::kNsPerSec + static_cast<Nanos>(i) * kPeriod;
    f[i].arrival_ns = f[i].t_ns;
    for (std::size_t k = 0; k < 22; ++k) {
      f[i].hand_rad[k] = 0.01 * static_cast<double>(i) + 0.001 * static_cast<double>(k);
    }
    f[i].cf = 0.5 + 0.01 * static_cast<double>(i);
    f[i].wrist = {0.3, 0.1, 1.0};
  }
  return f;
}

std::vector<v1::ClipFrame> stored_from(const std::vector<fusion::FusedFrame>& frames) {
  std::vector<v1::ClipFrame> out;
  for (const auto& f : frames) out.push_back(to_clip_frame(f, 22));
  return out;
}

const FieldDelta& field(const FrameComparison& c, const std::string& name) {
  for (const FieldDelta& f : c.fields) {
    if (f.field == name) return f;
  }
  throw std::runtime_error("no field " + name);
}

ReplayTolerance loose_time() {  // the default tolerance but for time: pairing is what these tests look at
  ReplayTolerance t;
  t.t_ns = 9 * kMs;
  return t;
}

TEST(ClipReplayPairing, ALateArrivalAndAnEarlyNextOnePairEachFrameWithItsOwn) {
  const auto stored_frames = distinct_frames(40);
  std::vector<fusion::FusedFrame> replayed = stored_frames;
  replayed[10].t_ns += 6 * kMs;  // 0.6 period late
  replayed[11].t_ns -= 3 * kMs;  // and the next one early: the two close together, then a gap
  const auto stored = stored_from(stored_frames);

  const FrameComparison c = compare_frames(stored, replayed, loose_time());
  EXPECT_EQ(c.paired, 40u);
  EXPECT_EQ(c.stored_only + c.replayed_only, 0u);
  EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << "frame " << field(c, "hand_rad").at_frame;
  EXPECT_EQ(field(c, "cf").max_abs, 0.0);
  EXPECT_EQ(field(c, "t_ns").max_abs, 6.0 * kMs);
  EXPECT_EQ(field(c, "t_ns").at_frame, 10u);
  EXPECT_TRUE(c.match) << (c.first_mismatch ? c.first_mismatch->field : "");

  // With the default 4 ms time tolerance the report names what really differs: frame 10's time.
  const FrameComparison d = compare_frames(stored, replayed, ReplayTolerance{});
  ASSERT_TRUE(d.first_mismatch);
  EXPECT_EQ(d.first_mismatch->frame, 10u);
  EXPECT_EQ(d.first_mismatch->field, "t_ns");
  EXPECT_EQ(field(d, "hand_rad").max_abs, 0.0);
}

TEST(ClipReplayPairing, AColdClockAtTheClipStartPairsInOrder) {
  const auto stored_frames = distinct_frames(60);
  const auto stored = stored_from(stored_frames);
  // A replay's clock fit starts at the first arrival and averages the later ones in, so its first frames are late
  // by the running mean of the arrivals' excess latency. A first record 7 ms late (0.7 period); a reader stalled
  // 25 or 40 ms, so that the records sampled meanwhile arrive with the first one, in a burst. (From about 50 ms
  // on the first frames are nearer the next samples' times for so long that the order gives way: see
  // clip_replay_align.hpp.)
  for (const Nanos stall_ns : {7 * kMs, 25 * kMs, 40 * kMs}) {
    const double first_ms = static_cast<double>(stall_ns) / kMs;
    std::vector<fusion::FusedFrame> replayed = stored_frames;
    Nanos excess_sum = 0;
    for (std::size_t k = 0; k < replayed.size(); ++k) {
      excess_sum += std::max<Nanos>(stall_ns - static_cast<Nanos>(k) * kPeriod, 0);
      replayed[k].t_ns += excess_sum / static_cast<Nanos>(k + 1);
    }
    const FrameComparison c = compare_frames(stored, replayed, ReplayTolerance{});
    EXPECT_EQ(c.paired, 60u) << first_ms;
    EXPECT_EQ(c.stored_only + c.replayed_only, 0u) << first_ms;
    EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << first_ms << " ms: frame " << field(c, "hand_rad").at_frame;
    EXPECT_EQ(field(c, "cf").max_abs, 0.0) << first_ms;
    ASSERT_TRUE(c.first_mismatch) << first_ms;  // the first frame's time is out: over 4 ms
    EXPECT_EQ(c.first_mismatch->frame, 0u) << first_ms;
    EXPECT_EQ(c.first_mismatch->field, "t_ns") << first_ms;
  }
}

TEST(ClipReplayPairing, AChangedHandAngleAmongJitteredFramesIsReportedWithItsFrameAndField) {
  const auto frames = distinct_frames(40);
  std::vector<fusion::FusedFrame> replayed = frames;
  replayed[20].t_ns += 6 * kMs;
  replayed[21].t_ns -= 3 * kMs;
  auto stored = stored_from(frames);
  stored[12].set_hand_rad(3, stored[12].hand_rad(3) + 0.002);  // before the jitter: the first mismatch
  stored[30].set_hand_rad(5, stored[30].hand_rad(5) + 0.004);  // after it: the largest

  const FrameComparison c = compare_frames(stored, replayed, loose_time());
  EXPECT_FALSE(c.match);
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->frame, 12u);
  EXPECT_EQ(c.first_mismatch->field, "hand_rad");
  EXPECT_NEAR(c.first_mismatch->delta, 0.002, 1e-12);
  EXPECT_NEAR(field(c, "hand_rad").max_abs, 0.004, 1e-12);
  EXPECT_EQ(field(c, "hand_rad").at_frame, 30u);
  EXPECT_EQ(c.paired, 40u);
}

TEST(ClipReplayPairing, ADroppedFrameAmongJitteredFramesIsUnpairedAtItsIndexAndTheRestPairInOrder) {
  const auto frames = distinct_frames(40);
  std::vector<fusion::FusedFrame> replayed = frames;
  replayed[10].t_ns += 6 * kMs;
  replayed[11].t_ns -= 3 * kMs;
  auto stored_all = stored_from(frames);

  // The clip lost frame 25 (stored index 25 is now the 26th glove sample's frame).
  std::vector<v1::ClipFrame> stored = stored_all;
  stored.erase(stored.begin() + 25);
  const FrameComparison c = compare_frames(stored, replayed, loose_time());
  EXPECT_FALSE(c.match);
  EXPECT_EQ(c.paired, 39u);
  EXPECT_EQ(c.replayed_only, 1u);
  EXPECT_EQ(c.stored_only, 0u);
  EXPECT_EQ(c.unpaired_inside, 1u);
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->frame, 25u);
  EXPECT_EQ(c.first_mismatch->field, "unpaired");
  EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << "frame " << field(c, "hand_rad").at_frame;

  // The replay lost frame 25 instead.
  std::vector<fusion::FusedFrame> short_replay = replayed;
  short_replay.erase(short_replay.begin() + 25);
  const FrameComparison d = compare_frames(stored_all, short_replay, loose_time());
  EXPECT_EQ(d.paired, 39u);
  EXPECT_EQ(d.stored_only, 1u);
  EXPECT_EQ(d.unpaired_inside, 1u);
  ASSERT_TRUE(d.first_mismatch);
  EXPECT_EQ(d.first_mismatch->frame, 25u);
  EXPECT_EQ(d.first_mismatch->field, "unpaired");
  EXPECT_EQ(field(d, "hand_rad").max_abs, 0.0) << "frame " << field(d, "hand_rad").at_frame;

  // Six frames before the end a lost frame may be paired one sample off (clip_replay_align.hpp): still reported,
  // at its frame.
  std::vector<v1::ClipFrame> late_loss = stored_all;
  late_loss.erase(late_loss.begin() + 34);
  const FrameComparison e = compare_frames(late_loss, replayed, loose_time());
  EXPECT_FALSE(e.match);
  ASSERT_TRUE(e.first_mismatch);
  EXPECT_EQ(e.first_mismatch->frame, 34u);
}

TEST(ClipReplayPairing, FramesMissingAtTheEndsAreEdgesNotLosses) {
  const auto frames = distinct_frames(40);
  auto stored = stored_from(frames);
  // The stored clip begins two frames earlier (samples from before the take's first raw chunk) and the replay
  // goes on two frames longer (records whose frames the recorder made after the take ended).
  std::vector<fusion::FusedFrame> replayed(frames.begin() + 2, frames.end());
  for (std::size_t k = 0; k < 2; ++k) {
    fusion::FusedFrame extra = frames.back();
    extra.t_ns += static_cast<Nanos>(k + 1) * kPeriod;
    extra.hand_rad[0] += 1.0;
    replayed.push_back(extra);
  }
  replayed[0].t_ns += 6 * kMs;  // and the replay's first frame is late
  const FrameComparison c = compare_frames(stored, replayed, loose_time());
  EXPECT_EQ(c.paired, 38u);
  EXPECT_EQ(c.stored_only, 2u);
  EXPECT_EQ(c.replayed_only, 2u);
  EXPECT_EQ(c.unpaired_inside, 0u);
  EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << "frame " << field(c, "hand_rad").at_frame;
  EXPECT_TRUE(c.match) << (c.first_mismatch ? c.first_mismatch->field : "");
}

// ---- replay_clip on a clip recorded the way graspd records one: its Fuser's clocks warm from the samples before
// the take, the take's first glove record 0.6 period late and the next one on time. ----

constexpr Nanos kTake = replay_testing::kT0;  // the take's start on the host clock
constexpr int kLeadIn = 300;                  // glove records before the take (3 s): the recorder's clocks are warm
constexpr int kTakeRecords = 150;
constexpr Nanos kLateFirstNs = 6 * kMs;

constexpr auto by_time = [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); };

struct Recording {
  std::vector<std::pair<Nanos, std::vector<std::uint8_t>>> glove_bytes, exo_bytes;  // in the take
  std::vector<std::pair<Nanos, fusion::FusedFrame>> frames;                         // written at, frame
};

core::GloveSample glove_record(int i, Nanos arrival, std::vector<std::uint8_t>& bytes) {
  const Nanos device = kTake - kLeadIn * kPeriod + i * kPeriod;
  drivers::cyberglove::RecordSpec spec;
  for (int k = 0; k < 22; ++k) spec.raw.push_back(static_cast<std::uint16_t>(120 + 60 * std::sin(0.07 * i + k)));
  spec.ticks = static_cast<std::uint32_t>(device * core::kGloveTickHz / core::kNsPerSec);  // 1152 ticks a period
  spec.status = drivers::cyberglove::GloveStatus{true, false, false};
  drivers::cyberglove::encode_record(bytes, drivers::cyberglove::RecordFormat{22, true, true, false}, spec);
  core::GloveSample g;
  g.host_ns = arrival;
  g.ticks = spec.ticks;
  g.device_ns = drivers::cyberglove::TickClock::ticks_to_ns(*spec.ticks);
  g.status = drivers::cyberglove::encode_status(*spec.status);
  g.sensors = 22;
  std::copy(spec.raw.begin(), spec.raw.end(), g.raw.begin());
  return g;
}

// Both devices from 3 s before the take to its end, fused in arrival order by one Fuser (as graspd's pipeline
// does); the take keeps the raw bytes that arrived from its start (the exoskeleton's from 30 ms before, so the
// replay has the arm around the first glove sample) and the frames of the glove samples that arrived in it.
Recording record(const core::Subject& subject) {
  Recording rec;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> latency_us(1000, 3000);
  std::vector<std::tuple<Nanos, int, core::GloveSample, core::ExoSample, std::vector<std::uint8_t>>> arrivals;
  for (int i = 0; i < kLeadIn + kTakeRecords; ++i) {
    Nanos arrival = kTake - kLeadIn * kPeriod + i * kPeriod + latency_us(rng) * core::kNsPerUs;
    if (i == kLeadIn) arrival += kLateFirstNs;  // the take's first record 0.6 period late, the next on time
    std::vector<std::uint8_t> bytes;
    const core::GloveSample g = glove_record(i, arrival, bytes);
    arrivals.emplace_back(arrival, 0, g, core::ExoSample{}, bytes);
  }
  const Nanos exo_start = kTake - kLeadIn * kPeriod;
  for (int i = 0; exo_start + i * core::kNsPerSec / 120 < kTake + kTakeRecords * kPeriod; ++i) {
    const Nanos arrival = exo_start + i * core::kNsPerSec / 120 + latency_us(rng) * core::kNsPerUs;
    std::vector<std::uint8_t> bytes;
    const core::ExoSample e = replay_testing::exo_frame(i, arrival, bytes);
    arrivals.emplace_back(arrival, 1, core::GloveSample{}, e, bytes);
  }
  std::stable_sort(arrivals.begin(), arrivals.end(), by_time);
  fusion::FuserOptions o;
  o.max_delay_ns = 40 * kMs;
  auto fuser = fusion::Fuser::create(subject, o);
  EXPECT_TRUE(fuser);
  std::vector<fusion::FusedFrame> out;
  for (const auto& [t, kind, g, e, bytes] : arrivals) {
    kind == 0 ? fuser->add_glove(g) : fuser->add_exo(e);
    if (kind == 0 && t >= kTake) rec.glove_bytes.push_back({t, bytes});
    if (kind == 1 && t >= kTake - 30 * kMs) rec.exo_bytes.push_back({t, bytes});
    out.clear();
    fuser->poll(t, out);
    for (const auto& f : out) if (f.arrival_ns >= kTake) rec.frames.push_back({t, f});
  }
  out.clear();
  fuser->flush(out);
  for (const auto& f : out) rec.frames.push_back({kTake + (kTakeRecords + 5) * kPeriod, f});
  return rec;
}

std::vector<std::uint8_t> write_take(const std::string& dir, const core::Subject& subject, const Recording& rec,
                                     const std::vector<v1::ClipFrame>& frames) {
  PosixFileSystem fs;
  auto w = ClipWriter::open(fs, dir, "T01", replay_testing::header_for(subject), kTake - 30 * kMs);
  EXPECT_TRUE(w);
  std::vector<std::tuple<Nanos, int, std::size_t>> order;  // written at, kind (0 glove, 1 exo, 2 frame), index
  for (std::size_t i = 0; i < rec.glove_bytes.size(); ++i) order.emplace_back(rec.glove_bytes[i].first, 0, i);
  for (std::size_t i = 0; i < rec.exo_bytes.size(); ++i) order.emplace_back(rec.exo_bytes[i].first, 1, i);
  for (std::size_t i = 0; i < frames.size() && i < rec.frames.size(); ++i) {
    order.emplace_back(rec.frames[i].first, 2, i);  // at the times the recorder wrote them
  }
  std::stable_sort(order.begin(), order.end(), by_time);
  for (const auto& [t, kind, i] : order) {
    if (kind == 2) {
      EXPECT_TRUE((*w)->append_frame(frames[i], t));
      continue;
    }
    const auto& tb = kind == 0 ? rec.glove_bytes[i] : rec.exo_bytes[i];
    const auto device = kind == 0 ? v1::CLIP_DEVICE_CYBERGLOVE : v1::CLIP_DEVICE_GYPSY;
    const std::string data(tb.second.begin(), tb.second.end());
    EXPECT_TRUE((*w)->append_raw(testing::raw_chunk(device, v1::RAW_DIRECTION_FROM_DEVICE, tb.first, data), tb.first));
  }
  auto done = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", kTake + 2 * core::kNsPerSec);
  EXPECT_TRUE(done);
  auto bytes = read_whole_file(*done);
  EXPECT_TRUE(bytes);
  return bytes ? *bytes : std::vector<std::uint8_t>{};
}

std::vector<v1::ClipFrame> as_stored(const Recording& rec) {
  std::vector<v1::ClipFrame> out;
  for (const auto& [t, f] : rec.frames) out.push_back(to_clip_frame(f, 22));
  return out;
}

TEST_F(ClipReplayTest, ATakeWhoseFirstGloveRecordArrivedLateReplaysFrameForFrame) {
  const Recording rec = record(subject_);
  ASSERT_GE(rec.frames.size(), static_cast<std::size_t>(kTakeRecords - 2));
  ReplayOptions opt;
  opt.tolerance = loose_time();
  auto r = replay_clip(write_take(dir(), subject_, rec, as_stored(rec)), opt);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_TRUE(r->re_fused);
  const FrameComparison& c = r->comparison;
  // Warmed from the take's own arrivals, the replay's clock puts the late first record where the recorder's did.
  ASSERT_FALSE(r->frames.empty());
  EXPECT_LT(std::llabs(r->frames.front().t_ns - r->contents.frames.front().t_ns()), kMs);
  EXPECT_EQ(c.unpaired_inside, 0u);
  EXPECT_LE(c.stored_only, 1u);
  EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << "frame " << field(c, "hand_rad").at_frame;
  EXPECT_EQ(field(c, "cf").max_abs, 0.0) << "frame " << field(c, "cf").at_frame;
  EXPECT_TRUE(c.match) << (c.first_mismatch ? c.first_mismatch->field : "") << " at frame "
                       << (c.first_mismatch ? c.first_mismatch->frame : 0);

  // Started cold (--cold-clocks), the replay's first frame is over half a period after the recorder's, and the
  // frames still pair in order, each with its own.
  opt.warm_clocks = false;
  std::filesystem::remove_all(dir());
  std::filesystem::create_directories(dir());
  auto cold = replay_clip(write_take(dir(), subject_, rec, as_stored(rec)), opt);
  ASSERT_TRUE(cold) << cold.error().message;
  ASSERT_FALSE(cold->frames.empty());
  EXPECT_GT(cold->frames.front().t_ns - cold->contents.frames.front().t_ns(), kPeriod / 2);
  EXPECT_EQ(cold->comparison.unpaired_inside, 0u);
  EXPECT_EQ(field(cold->comparison, "hand_rad").max_abs, 0.0);
  EXPECT_TRUE(cold->comparison.match);
}

TEST_F(ClipReplayTest, AChangedAngleOrADroppedFrameInALateStartingTakeIsReportedAtItsFrame) {
  const Recording rec = record(subject_);
  ReplayOptions opt;
  opt.tolerance = loose_time();
  std::vector<v1::ClipFrame> changed = as_stored(rec);
  ASSERT_GT(changed.size(), 100u);
  changed[40].set_hand_rad(7, changed[40].hand_rad(7) + 0.01);
  auto r = replay_clip(write_take(dir(), subject_, rec, changed), opt);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->comparison.match);
  ASSERT_TRUE(r->comparison.first_mismatch);
  EXPECT_EQ(r->comparison.first_mismatch->frame, 40u);
  EXPECT_EQ(r->comparison.first_mismatch->field, "hand_rad");
  EXPECT_NEAR(r->comparison.first_mismatch->delta, 0.01, 1e-9);
  EXPECT_EQ(field(r->comparison, "hand_rad").at_frame, 40u);
  EXPECT_EQ(r->comparison.unpaired_inside, 0u);

  std::vector<v1::ClipFrame> dropped = as_stored(rec);
  dropped.erase(dropped.begin() + 70);  // stored frame 70 is now the next glove sample's
  std::filesystem::remove_all(dir());
  std::filesystem::create_directories(dir());
  auto d = replay_clip(write_take(dir(), subject_, rec, dropped), opt);
  ASSERT_TRUE(d) << d.error().message;
  const FrameComparison& c = d->comparison;
  EXPECT_FALSE(c.match);
  EXPECT_EQ(c.unpaired_inside, 1u);  // the dropped frame's glove sample, re-fused with no stored frame
  ASSERT_TRUE(c.first_mismatch);
  EXPECT_EQ(c.first_mismatch->frame, 70u);
  EXPECT_EQ(c.first_mismatch->field, "unpaired");
  EXPECT_EQ(field(c, "hand_rad").max_abs, 0.0) << "frame " << field(c, "hand_rad").at_frame;  // no slip after it
}

}  // namespace
}  // namespace graspd::recorder
