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

namespace graspd::recorder {
namespace {

namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;
using core::Nanos;

constexpr Nanos kT0 = 5'000 * core::kNsPerSec;
constexpr int kGloveRecords = 150;  // 1.5 s at 100 Hz
constexpr int kExoFrames = 180;     // 1.5 s at 120 Hz

core::Subject test_subject() {
  auto s = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  if (!s) throw std::runtime_error(s.error().message);
  return *s;
}

v1::ClipHeader header_for(const core::Subject& s) {
  v1::ClipHeader h;
  h.set_format_version(1);
  h.set_subject_id(s.id);
  recorder::fill_clip_calibration(s, *h.mutable_calibration());
  auto* glove = h.add_devices();
  glove->set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  glove->set_name("cyberglove");
  (*glove->mutable_options())["sensors"] = "22";
  (*glove->mutable_options())["timestamp"] = "1";
  (*glove->mutable_options())["status"] = "1";
  auto* exo = h.add_devices();
  exo->set_device(v1::CLIP_DEVICE_GYPSY);
  exo->set_name("gypsy");
  (*exo->mutable_options())["channels"] = "7";
  h.set_start_host_ns(kT0);
  h.set_clip_name("T01");
  return h;
}

struct Streams {
  std::vector<std::pair<Nanos, std::vector<std::uint8_t>>> glove_bytes, exo_bytes;  // arrival, bytes
  std::vector<core::GloveSample> glove;                                            // the same, as values
  std::vector<core::ExoSample> exo;
};

// A hand closing and opening and an arm swinging; arrivals 1–3 ms after sampling (deterministic jitter).
Streams make_streams() {
  Streams s;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> jitter_us(1000, 3000);
  const cg::RecordFormat format{22, true, true, false};
  for (int i = 0; i < kGloveRecords; ++i) {
    const Nanos device = (i + 1) * 10 * core::kNsPerMs;
    cg::RecordSpec spec;
    for (int k = 0; k < 22; ++k) spec.raw.push_back(static_cast<std::uint16_t>(100 + 50 * std::sin(0.05 * i + k)));
    spec.ticks = static_cast<std::uint32_t>(device * core::kGloveTickHz / core::kNsPerSec);
    spec.status = cg::GloveStatus{true, false, false};
    const Nanos arrival = kT0 + device + jitter_us(rng) * core::kNsPerUs;
    std::vector<std::uint8_t> bytes;
    cg::encode_record(bytes, format, spec);
    s.glove_bytes.push_back({arrival, bytes});
    core::GloveSample g;
    g.host_ns = arrival;
    g.ticks = spec.ticks;
    g.device_ns = cg::TickClock::ticks_to_ns(*spec.ticks);
    g.status = cg::encode_status(*spec.status);
    g.sensors = 22;
    std::copy(spec.raw.begin(), spec.raw.end(), g.raw.begin());
    s.glove.push_back(g);
  }
  for (int i = 0; i < kExoFrames; ++i) {
    gy::Frame f;
    f.counter = static_cast<std::uint16_t>(i);
    f.channel_count = 7;
    for (int k = 0; k < 7; ++k) f.channels[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(2048 + 300 * std::sin(0.02 * i + k));
    const Nanos arrival = kT0 + i * core::kNsPerSec / 120 + jitter_us(rng) * core::kNsPerUs;
    s.exo_bytes.push_back({arrival, gy::encode_serial(f)});
    core::ExoSample e;
    e.host_ns = arrival;
    e.counter = f.counter;
    e.device_ns = i * core::kNsPerSec / 120;
    e.channels = 7;
    std::copy_n(f.channels.begin(), 7, e.raw.begin());
    s.exo.push_back(e);
  }
  return s;
}

// What the recorder stores: the values (not the bytes) fused in arrival order, as `sim dataset` fuses them.
std::vector<fusion::FusedFrame> reference_frames(const core::Subject& subject, const Streams& s) {
  fusion::FuserOptions o;
  o.max_delay_ns = 40 * core::kNsPerMs;
  auto fuser = fusion::Fuser::create(subject, o);
  EXPECT_TRUE(fuser);
  std::vector<fusion::FusedFrame> out;
  std::size_t gi = 0, ei = 0;
  while (gi < s.glove.size() || ei < s.exo.size()) {
    const bool glove = ei >= s.exo.size() || (gi < s.glove.size() && s.glove[gi].host_ns < s.exo[ei].host_ns);
    const Nanos now = glove ? s.glove[gi].host_ns : s.exo[ei].host_ns;
    glove ? fuser->add_glove(s.glove[gi++]) : fuser->add_exo(s.exo[ei++]);
    fuser->poll(now, out);
  }
  fuser->flush(out);
  return out;
}

struct ClipOptions {
  bool with_exo = true;
  int garbage_glove_record = -1;  // this glove record's bytes are garbled before writing (CRC stays good)
  bool with_startup = false;      // the glove's start-up exchange copied after the header (RawChunk.startup)
};

constexpr Nanos kStartupNs = kT0 - 3 * core::kNsPerSec;  // the glove started 3 s before the take

// The glove's start-up as a take carries it: commands, answers, and two records that streamed before the device
// was reported live (valid records: a replay that decoded them would find frames the take does not hold).
std::vector<v1::RawChunk> startup_chunks() {
  std::vector<v1::RawChunk> out;
  auto add = [&](v1::RawDirection dir, Nanos t, std::vector<std::uint8_t> bytes) {
    v1::RawChunk r;
    r.set_device(v1::CLIP_DEVICE_CYBERGLOVE);
    r.set_direction(dir);
    r.set_host_ns(t);
    r.set_data(std::string(bytes.begin(), bytes.end()));
    r.set_startup(true);
    out.push_back(r);
  };
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs, {0x03});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 50 * core::kNsPerMs, {'?', 'G'});
  add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + 52 * core::kNsPerMs, {'?', 'G', 0x03, 0x00});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 60 * core::kNsPerMs, {'S'});
  for (int i = 0; i < 2; ++i) {
    cg::RecordSpec spec;
    for (int k = 0; k < 22; ++k) spec.raw.push_back(static_cast<std::uint16_t>(60 + k));
    spec.ticks = static_cast<std::uint32_t>(1000 + i);
    spec.status = cg::GloveStatus{true, false, false};
    std::vector<std::uint8_t> bytes;
    cg::encode_record(bytes, cg::RecordFormat{22, true, true, false}, spec);
    add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + (70 + 10 * i) * core::kNsPerMs, bytes);
  }
  return out;
}

std::vector<std::uint8_t> write_clip(const std::string& dir, const core::Subject& subject,
                                     const std::vector<fusion::FusedFrame>& frames, ClipOptions opt = {}) {
  const Streams s = make_streams();
  PosixFileSystem fs;
  auto w = ClipWriter::open(fs, dir, "T01", header_for(subject), kT0);
  EXPECT_TRUE(w);
  if (opt.with_startup) {
    for (const v1::RawChunk& r : startup_chunks()) EXPECT_TRUE((*w)->append_raw(r, kT0));
  }
  std::vector<std::tuple<Nanos, int, std::size_t>> order;  // time, kind (0 glove, 1 exo, 2 frame), index
  for (std::size_t i = 0; i < s.glove_bytes.size(); ++i) order.emplace_back(s.glove_bytes[i].first, 0, i);
  if (opt.with_exo) for (std::size_t i = 0; i < s.exo_bytes.size(); ++i) order.emplace_back(s.exo_bytes[i].first, 1, i);
  for (std::size_t i = 0; i < frames.size(); ++i) order.emplace_back(frames[i].arrival_ns, 2, i);
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
  for (const auto& [t, kind, i] : order) {
    if (kind == 2) {
      EXPECT_TRUE((*w)->append_frame(to_clip_frame(frames[i], 22), t));
      continue;
    }
    const auto& tb = kind == 0 ? s.glove_bytes[i] : s.exo_bytes[i];
    v1::RawChunk r;
    r.set_device(kind == 0 ? v1::CLIP_DEVICE_CYBERGLOVE : v1::CLIP_DEVICE_GYPSY);
    r.set_direction(v1::RAW_DIRECTION_FROM_DEVICE);
    r.set_host_ns(tb.first);
    std::string data(tb.second.begin(), tb.second.end());
    if (kind == 0 && static_cast<int>(i) == opt.garbage_glove_record) data[5] = 0;  // a 0 sensor byte: bad record
    r.set_data(data);
    EXPECT_TRUE((*w)->append_raw(r, tb.first));
  }
  auto done = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", kT0 + 2 * core::kNsPerSec);
  EXPECT_TRUE(done);
  auto bytes = read_whole_file(*done);
  EXPECT_TRUE(bytes);
  return *bytes;
}

class ClipReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("clip_replay_test_" + std::to_string(::getpid()) + "_" +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir() const { return dir_.string(); }
  std::filesystem::path dir_;
  core::Subject subject_ = test_subject();
};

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
  for (const FieldDelta& f : c.fields) EXPECT_EQ(f.max_abs, 0.0) << f.field;  // same samples, same Fuser: exact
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
  EXPECT_EQ(r->contents.skipped[0].bad.reason, "CRC32C mismatch");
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
  EXPECT_FALSE(r->refused);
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

namespace graspd::recorder {
namespace {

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

}  // namespace
}  // namespace graspd::recorder
