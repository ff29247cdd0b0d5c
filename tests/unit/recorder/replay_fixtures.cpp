// The clip replay tests' fixtures (see replay_fixtures.hpp).
#include "tests/unit/recorder/replay_fixtures.hpp"

#include <cmath>
#include <random>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/codec.hpp"
#include "recorder/clip_frame.hpp"
#include "recorder/clip_writer.hpp"
#include "recorder/file_sink.hpp"
#include "recorder/session.hpp"
#include "tests/unit/recorder/clip_fixtures.hpp"

namespace graspd::recorder::replay_testing {

namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;

core::Subject test_subject() {
  auto s = core::load_subject(std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/S01.toml");
  if (!s) throw std::runtime_error(s.error().message);
  return *s;
}

v1::ClipHeader header_for(const core::Subject& s, bool bare_glove_options) {
  v1::ClipHeader h;
  h.set_format_version(1);
  h.set_subject_id(s.id);
  recorder::fill_clip_calibration(s, *h.mutable_calibration());
  auto* glove = h.add_devices();
  glove->set_device(v1::CLIP_DEVICE_CYBERGLOVE);
  glove->set_name("cyberglove");
  if (!bare_glove_options) {
    (*glove->mutable_options())["sensors"] = "22";
    (*glove->mutable_options())["timestamp"] = "1";
    (*glove->mutable_options())["status"] = "1";
  }
  auto* exo = h.add_devices();
  exo->set_device(v1::CLIP_DEVICE_GYPSY);
  exo->set_name("gypsy");
  (*exo->mutable_options())["channels"] = "7";
  h.set_start_host_ns(kT0);
  h.set_clip_name("T01");
  return h;
}

core::ExoSample exo_frame(int i, Nanos arrival, std::vector<std::uint8_t>& bytes) {
  gy::Frame f;
  f.counter = static_cast<std::uint16_t>(i);
  f.channel_count = 7;
  for (int k = 0; k < 7; ++k) {
    f.channels[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(2048 + 300 * std::sin(0.02 * i + k));
  }
  bytes = gy::encode_serial(f);
  core::ExoSample e;
  e.host_ns = arrival;
  e.counter = f.counter;
  e.device_ns = i * core::kNsPerSec / 120;
  e.channels = 7;
  std::copy_n(f.channels.begin(), 7, e.raw.begin());
  return e;
}

core::GloveSample glove_record_of(const std::vector<std::uint16_t>& raw, std::uint32_t ticks, Nanos arrival,
                                  std::vector<std::uint8_t>& bytes) {
  cg::RecordSpec spec;
  spec.raw = raw;
  spec.ticks = ticks;
  spec.status = cg::GloveStatus{true, false, false};
  cg::encode_record(bytes, cg::RecordFormat{22, true, true, false}, spec);
  core::GloveSample g;
  g.host_ns = arrival;
  g.ticks = spec.ticks;
  g.device_ns = cg::TickClock::ticks_to_ns(*spec.ticks);
  g.status = cg::encode_status(*spec.status);
  g.sensors = 22;
  std::copy(spec.raw.begin(), spec.raw.end(), g.raw.begin());
  return g;
}

// A hand closing and opening and an arm swinging; arrivals 1–3 ms after sampling (deterministic jitter).
Streams make_streams() {
  Streams s;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> jitter_us(1000, 3000);
  for (int i = 0; i < kGloveRecords; ++i) {
    const Nanos device = (i + 1) * 10 * core::kNsPerMs;
    std::vector<std::uint16_t> raw;
    for (int k = 0; k < 22; ++k) raw.push_back(static_cast<std::uint16_t>(100 + 50 * std::sin(0.05 * i + k)));
    const Nanos arrival = kT0 + device + jitter_us(rng) * core::kNsPerUs;
    std::vector<std::uint8_t> bytes;
    s.glove.push_back(glove_record_of(
        raw, static_cast<std::uint32_t>(device * core::kGloveTickHz / core::kNsPerSec), arrival, bytes));
    s.glove_bytes.push_back({arrival, bytes});
  }
  for (int i = 0; i < kExoFrames; ++i) {
    const Nanos arrival = kT0 + i * core::kNsPerSec / 120 + jitter_us(rng) * core::kNsPerUs;
    std::vector<std::uint8_t> bytes;
    s.exo.push_back(exo_frame(i, arrival, bytes));
    s.exo_bytes.push_back({arrival, std::move(bytes)});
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

std::vector<v1::RawChunk> startup_chunks() {
  std::vector<v1::RawChunk> out;
  auto add = [&](v1::RawDirection dir, Nanos t, std::vector<std::uint8_t> bytes) {
    out.push_back(testing::raw_chunk(v1::CLIP_DEVICE_CYBERGLOVE, dir, t, std::string(bytes.begin(), bytes.end())));
    out.back().set_startup(true);
  };
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs, {0x03});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 50 * core::kNsPerMs, {'?', 'G'});
  add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + 52 * core::kNsPerMs, {'?', 'G', 0x03, 0x00});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 53 * core::kNsPerMs, {'?', 'N'});
  add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + 54 * core::kNsPerMs, {'?', 'N', 22, 0x00});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 55 * core::kNsPerMs, {'T', 0x04, 0x80, 0x00, 0x01});
  add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + 56 * core::kNsPerMs, {'T', 0x00});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 57 * core::kNsPerMs, {'U', 0x01});
  add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + 58 * core::kNsPerMs, {'U', 0x00});
  add(v1::RAW_DIRECTION_TO_DEVICE, kStartupNs + 59 * core::kNsPerMs, {'D', 0x01});
  add(v1::RAW_DIRECTION_FROM_DEVICE, kStartupNs + 59 * core::kNsPerMs + 500'000, {'D', 0x00});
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
                                     const std::vector<fusion::FusedFrame>& frames, ClipOptions opt) {
  const Streams s = make_streams();
  PosixFileSystem fs;
  auto w = ClipWriter::open(fs, dir, "T01", header_for(subject, opt.bare_glove_options), kT0);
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
    std::string data(tb.second.begin(), tb.second.end());
    if (kind == 0 && static_cast<int>(i) == opt.garbage_glove_record) data[5] = 0;  // a 0 sensor byte: bad record
    const auto device = kind == 0 ? v1::CLIP_DEVICE_CYBERGLOVE : v1::CLIP_DEVICE_GYPSY;
    EXPECT_TRUE((*w)->append_raw(testing::raw_chunk(device, v1::RAW_DIRECTION_FROM_DEVICE, tb.first, data), tb.first));
  }
  auto done = (*w)->finish(v1::CLIP_STATUS_COMPLETE, "", kT0 + 2 * core::kNsPerSec);
  EXPECT_TRUE(done);
  auto bytes = read_whole_file(*done);
  EXPECT_TRUE(bytes);
  return *bytes;
}

}  // namespace graspd::recorder::replay_testing
