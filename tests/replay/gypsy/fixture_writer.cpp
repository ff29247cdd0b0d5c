// Writes the Gypsy replay regression captures (tests/replay/gypsy/cases/) from the project's encoders, so every
// fixture is reproducible and readable: serial captures (.cap), CAN candump logs (.candump) and a two-device
// capture pair (pair_gypsy.cap + pair_cyberglove.cap of the same time span).
// Usage: gypsy_fixture_writer DIR     (see README.md for the whole rebuild command)
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/channel_source.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/emulator.hpp"
#include "drivers/transport/candump.hpp"
#include "drivers/transport/capture.hpp"

namespace {

namespace gy = graspd::drivers::gypsy;
namespace tp = graspd::drivers::transport;
namespace cg = graspd::drivers::cyberglove;
using graspd::core::kNsPerSec;
using graspd::core::Nanos;
using Bytes = std::vector<std::uint8_t>;

constexpr Nanos kPeriodNs = kNsPerSec / 120;
constexpr Nanos kPairStartNs = 5'000'000'000'000;  // host_start_ns shared by both captures of the pair

// Frame k of a case: the built-in arm motion (as the emulator sends it).
gy::Frame arm_frame(std::int64_t k, int channels, std::uint16_t counter, bool gyro) {
  static gy::ArmMotionSource motion;
  gy::SourceFrame s;
  motion.next(k, k * kPeriodNs, s);
  gy::Frame f;
  f.counter = counter;
  f.channel_count = static_cast<std::uint8_t>(channels);
  std::copy_n(s.channels.begin(), channels, f.channels.begin());
  f.flags = s.contacts;
  f.gyro_present = gyro;
  if (gyro) f.gyro_centi_dps = *s.gyro_centi_dps;
  return f;
}

class SerialCase {
 public:
  explicit SerialCase(int channels) {
    header_.set("device", "gypsy");
    header_.set("serial", "115200 8N1");
    header_.set("channels", std::to_string(channels));
  }
  void note(const std::string& what) { header_.set("case", what); }
  void set(const std::string& k, const std::string& v) { header_.set(k, v); }
  void chunk(Nanos t_ns, Bytes bytes) { chunks_.push_back({t_ns, tp::Direction::from_device, std::move(bytes), 0}); }
  bool write(const std::string& path) const {
    std::ofstream out(path);
    out << tp::format_capture_header(header_);
    for (const auto& c : chunks_) out << tp::format_capture_chunk(c);
    return static_cast<bool>(out);
  }

 private:
  tp::CaptureHeader header_;
  std::vector<tp::CaptureChunk> chunks_;
};

// `frames` frames of the arm motion, one chunk each; edit(k, bytes) may change or replace a frame's bytes.
SerialCase stream_case(int channels, int frames, std::uint16_t first_counter, bool gyro,
                       const std::function<void(int k, Bytes& bytes, std::uint16_t& counter)>& edit = {}) {
  SerialCase c(channels);
  std::uint16_t counter = first_counter;
  for (int k = 0; k < frames; ++k, ++counter) {
    std::uint16_t sent = counter;
    Bytes b;
    if (edit) edit(k, b, sent);
    counter = sent;
    const Bytes frame = gy::encode_serial(arm_frame(k, channels, sent, gyro));
    if (b.empty()) b = frame;  // edit() left the chunk alone: the plain frame
    c.chunk(k * kPeriodNs, b);
  }
  return c;
}

bool write_candump(const std::string& path, int channels, int frames, const std::function<void(
    int k, std::vector<tp::CanFrame>&)>& edit) {
  std::ofstream out(path);
  out << "# graspd gypsy CAN fixture (candump -l format); read by graspctl decode --device gypsy --can\n";
  out << "# channels: " << channels << "\n# base_id: 0x300\n";
  for (int k = 0; k < frames; ++k) {
    const Nanos t = 1'700'000'000 * kNsPerSec + k * kPeriodNs;
    std::vector<tp::CanFrame> set = gy::to_can_frames(arm_frame(k, channels, static_cast<std::uint16_t>(k), false),
                                                      gy::kDefaultCanBaseId, t, 130'000);
    edit(k, set);
    for (const auto& f : set) out << tp::format_candump_line({f.host_ns, "can0", f, 0}) << "\n";
  }
  return static_cast<bool>(out);
}

bool write_glove_pair(const std::string& path, int records) {
  tp::CaptureHeader h;
  h.set("device", "cyberglove");
  h.set("serial", "115200 8N1");
  h.set("sensors", "22");
  h.set("timestamp", "1");
  h.set("status", "0");
  h.set("hires", "0");
  h.set("host_start_ns", std::to_string(kPairStartNs));
  h.set("case", "the glove half of a two-device pair: streamed S records at 100 Hz over the gypsy capture's span");
  std::ofstream out(path);
  out << tp::format_capture_header(h);
  cg::RecordFormat fmt;
  fmt.sensors = 22;
  fmt.timestamp = true;
  for (int k = 0; k < records; ++k) {
    cg::RecordSpec spec;
    for (int i = 0; i < 22; ++i) spec.raw.push_back(static_cast<std::uint16_t>(40 + (k * 3 + i * 7) % 200));
    spec.ticks = static_cast<std::uint32_t>(1152 * k + 77);
    Bytes b;
    cg::encode_record(b, fmt, spec);
    out << tp::format_capture_chunk({k * kNsPerSec / 100 + 3'000'000, tp::Direction::from_device, b, 0});
  }
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: gypsy_fixture_writer DIR\n";
    return 2;
  }
  const std::string dir = std::string(argv[1]) + "/";
  bool ok = true;

  SerialCase clean = stream_case(18, 40, 1000, true);
  clean.note("18 channels with the gyro block, 40 frames of the arm motion, nothing wrong");
  ok &= clean.write(dir + "clean.cap");

  SerialCase garbage = stream_case(7, 30, 0, false, [](int k, Bytes& b, std::uint16_t& c) {
    const Bytes frame = gy::encode_serial(arm_frame(k, 7, c, false));
    if (k == 0) b = {0x00, 0xFF, 0x47, 0x13};                       // line noise before the first frame
    if (k == 10) b = {0x47, 0x59, 0x07, 0x03, 0x00};               // a sync with an unknown version
    if (k == 20) b = {0x47, 0x59, 0x01, 0x00, 0x11};               // a sync with channel count 0
    b.insert(b.end(), frame.begin(), frame.end());
  });
  garbage.note("garbage before frame 0, a bad-version and a zero-count sync before frames 10 and 20");
  ok &= garbage.write(dir + "garbage.cap");

  SerialCase crc = stream_case(7, 30, 0, false, [](int k, Bytes& b, std::uint16_t& c) {
    b = gy::encode_serial(arm_frame(k, 7, c, false));
    if (k == 12) b[9] ^= 0x20;  // one flipped bit in channel 1
  });
  crc.note("frame 12 has a flipped bit (CRC failure): dropped, counted, and a counter gap of 1");
  ok &= crc.write(dir + "crc_failure.cap");

  SerialCase cut = stream_case(7, 30, 0, false, [](int k, Bytes& b, std::uint16_t& c) {
    b = gy::encode_serial(arm_frame(k, 7, c, false));
    if (k == 15) b.resize(11);  // the line dropped out mid-frame
  });
  cut.note("frame 15 is cut after 11 of 23 bytes; frame 16 follows it directly");
  ok &= cut.write(dir + "cut_frame.cap");

  SerialCase gap = stream_case(7, 30, 65520, false, [](int k, Bytes&, std::uint16_t& c) {
    if (k == 8) c = static_cast<std::uint16_t>(c + 5);  // five frames never sent
  });
  gap.note("counters 65520.. with five frames missing after the 8th, then the 65535 -> 0 wrap (not a gap)");
  ok &= gap.write(dir + "counter_gap.cap");

  ok &= write_candump(dir + "can_group_missing.candump", 18, 30, [](int k, std::vector<tp::CanFrame>& set) {
    if (k == 10) set.erase(set.begin() + 3);                      // group 2 of frame 10 lost
    if (k == 5) std::swap(set[1], set[4]);                        // groups out of order (still complete)
    if (k == 20) set.insert(set.begin() + 2, set[1]);             // a repeated group (identical: ignored)
  });

  SerialCase pair = stream_case(7, 120, 300, false);
  pair.set("host_start_ns", std::to_string(kPairStartNs));
  pair.note("the exoskeleton half of a two-device pair: 1 s at 120 Hz; pair_cyberglove.cap spans the same second");
  ok &= pair.write(dir + "pair_gypsy.cap");
  ok &= write_glove_pair(dir + "pair_cyberglove.cap", 100);

  if (!ok) {
    std::cerr << "gypsy_fixture_writer: writing into " << dir << " failed\n";
    return 1;
  }
  std::cout << "gypsy_fixture_writer: wrote the cases into " << dir << "\n";
  return 0;
}
