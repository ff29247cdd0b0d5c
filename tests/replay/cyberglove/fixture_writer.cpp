// Writes the CyberGlove replay captures (*.cap) of this folder from the codec's encoder and the emulator's
// replies: the driver's exact start-up transcript, then the case's device bytes. Run by rebuild.sh.
//   cyberglove_fixture_writer OUTPUT_DIR
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/emulator.hpp"
#include "drivers/transport/capture.hpp"

namespace cg = graspd::drivers::cyberglove;
namespace tr = graspd::drivers::transport;
using Bytes = std::vector<std::uint8_t>;

namespace {

constexpr graspd::core::Nanos kUs = 1000;

// A capture under construction: '>' lines as the driver writes them, '<' lines from the emulator or the case.
struct Transcript {
  explicit Transcript(cg::EmulatorConfig cfg) : emu(cfg, 0) {}
  void to_device(const Bytes& b) { add(tr::Direction::to_device, b, 100 * kUs); }
  void from_device(const Bytes& b, graspd::core::Nanos dt = 500 * kUs) {
    if (!b.empty()) add(tr::Direction::from_device, b, dt);
  }
  // The driver sends `cmd`; the emulator answers.
  void exchange(const Bytes& cmd, graspd::core::Nanos dt = 500 * kUs) {
    to_device(cmd);
    Bytes out;
    emu.receive(cmd, t_ns, out);
    from_device(out, dt);
  }
  void add(tr::Direction dir, const Bytes& b, graspd::core::Nanos dt) {
    t_ns += dt;
    cap.chunks.push_back(tr::CaptureChunk{t_ns, dir, b, 0});
  }
  cg::GloveEmulator emu;
  tr::Capture cap;
  graspd::core::Nanos t_ns = 0;
};

struct Case {
  std::string name;
  std::string what;
  cg::RecordFormat format;
  std::function<void(Transcript&, const cg::RecordFormat&)> stream;  // device bytes after the start-up
  std::function<void(Transcript&)> before;                           // device bytes before the driver's 0x03
  bool answers = true;
};

std::vector<std::uint16_t> values(int n, int frame, bool hires = false) {
  std::vector<std::uint16_t> v;
  for (int i = 0; i < n; ++i) {
    int x = 20 + ((frame * 13 + i * 29) % 220);  // includes 'S' (83) and 'G' (71) bytes
    v.push_back(static_cast<std::uint16_t>(hires ? x * 17 : x));
  }
  return v;
}

Bytes record(const cg::RecordFormat& f, int frame, std::uint32_t ticks, char error = 0, cg::TimestampStyle st = {}) {
  cg::RecordSpec s;
  s.raw = values(f.sensors, frame, f.hires);
  if (f.timestamp) s.ticks = ticks;
  if (f.status) s.status = cg::GloveStatus{true, frame % 3 == 0, frame % 2 == 0};
  s.error = error;
  s.style = st;
  char tc[64];
  std::snprintf(tc, sizeof tc, "10:20:%02d:%02d:%d", (frame / 90) % 60, (frame / 3) % 30, frame % 3);
  s.timecode = tc;
  Bytes out;
  cg::encode_record(out, f, s);
  return out;
}

constexpr std::uint32_t kTick0 = 0x00123456;
constexpr std::uint32_t kTicksPerRecord = 1152;  // 100 Hz

void clean_stream(Transcript& t, const cg::RecordFormat& f) {
  for (int i = 0; i < 12; ++i) t.from_device(record(f, i, kTick0 + i * kTicksPerRecord), 10'000 * kUs);
}

void startup(Transcript& t, const cg::RecordFormat& f) {
  t.to_device({cg::kCtrlC});
  Bytes out;
  t.emu.receive(Bytes{cg::kCtrlC}, t.t_ns, out);
  t.from_device(out);
  t.t_ns += 50'000 * kUs;  // the driver's settle time
  for (std::uint8_t q : {'G', 'S', 'N', 'R'}) t.exchange({'?', q});
  t.exchange(cg::command_period(1152, 1));
  t.exchange(cg::command_flag('U', f.status));
  t.exchange(cg::command_flag('D', f.timestamp));
  if (f.hires) {
    t.exchange({'1', 'e', 'u'});
    t.exchange({'1', 'S'});
    t.emu.receive(Bytes{cg::kCtrlC}, t.t_ns, out);  // the fixture's records replace the emulator's
  } else {
    t.to_device({'S'});
  }
}

void never_answers(Transcript& t) {
  t.to_device({cg::kCtrlC});
  for (int i = 0; i < 3; ++i) t.add(tr::Direction::to_device, {'?', 'G'}, 250'000 * kUs);
  t.add(tr::Direction::to_device, {cg::kCtrlR}, 250'000 * kUs);
  for (int i = 0; i < 3; ++i) t.add(tr::Direction::to_device, {'?', 'G'}, (i == 0 ? 2'500'000 : 250'000) * kUs);
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (int n : {18, 22}) {
    for (int ts = 0; ts < 2; ++ts) {
      for (int st = 0; st < 2; ++st) {
        const std::string name = "clean_" + std::to_string(n) + (ts ? "_ts" : "") + (st ? "_status" : "");
        out.push_back({name, "clean stream, " + std::to_string(n) + " sensors", {n, ts == 1, st == 1, false},
                       clean_stream, nullptr});
      }
    }
  }
  const cg::RecordFormat f22{22, true, true, false};
  out.push_back({"leading_garbage", "garbage (with NULs and lead bytes) before the first record", f22,
                 [](Transcript& t, const cg::RecordFormat& f) {
                   t.from_device({0x11, 0x53, 0x00, 0x47, 0x7f, 0x13, 0x00, 0x65});
                   clean_stream(t, f);
                 }, nullptr});
  out.push_back({"garbage_inside_record", "three stray bytes inside record 4", f22,
                 [](Transcript& t, const cg::RecordFormat& f) {
                   for (int i = 0; i < 8; ++i) {
                     Bytes r = record(f, i, kTick0 + i * kTicksPerRecord);
                     if (i == 4) r.insert(r.begin() + 9, {0xAA, 0x53, 0x01});
                     t.from_device(r, 10'000 * kUs);
                   }
                 }, nullptr});
  out.push_back({"record_cut_short", "record 3 loses its last 9 bytes", f22,
                 [](Transcript& t, const cg::RecordFormat& f) {
                   for (int i = 0; i < 8; ++i) {
                     Bytes r = record(f, i, kTick0 + i * kTicksPerRecord);
                     if (i == 3) r.resize(r.size() - 9);
                     t.from_device(r, 10'000 * kUs);
                   }
                 }, nullptr});
  out.push_back({"zero_sensor_byte", "record 2 has a 0 where sensor 5 should be", {18, false, true, false},
                 [](Transcript& t, const cg::RecordFormat& f) {
                   for (int i = 0; i < 6; ++i) {
                     Bytes r = record(f, i, 0);
                     if (i == 2) r[6] = 0x00;
                     t.from_device(r, 10'000 * kUs);
                   }
                 }, nullptr});
  out.push_back({"es_records", "records 2..4 carry es (sample rate too fast)", f22,
                 [](Transcript& t, const cg::RecordFormat& f) {
                   for (int i = 0; i < 7; ++i)
                     t.from_device(record(f, i, kTick0 + i * kTicksPerRecord, (i >= 2 && i <= 4) ? 's' : 0),
                                   10'000 * kUs);
                 }, nullptr});
  out.push_back({"eg_records", "the glove is unplugged from the box after record 3 (eg, status bit 0 clear)",
                 {18, true, true, false},
                 [](Transcript& t, const cg::RecordFormat& f) {
                   for (int i = 0; i < 7; ++i) {
                     cg::RecordSpec s;
                     s.raw = values(18, i);
                     s.ticks = kTick0 + i * kTicksPerRecord;
                     s.status = cg::GloveStatus{i < 4, false, false};
                     s.error = i < 4 ? 0 : 'g';
                     Bytes b;
                     cg::encode_record(b, f, s);
                     t.from_device(b, 10'000 * kUs);
                   }
                 }, nullptr});
  out.push_back({"left_streaming", "a glove left streaming (D 1 U 0) when the driver starts", f22, clean_stream,
                 [](Transcript& t) {
                   const cg::RecordFormat old{22, true, false, false};
                   for (int i = 0; i < 5; ++i) t.from_device(record(old, 40 + i, 0x10000 + i * 1152), 10'000 * kUs);
                 }});
  out.push_back({"timestamp_flag_bits", "each count byte 0 in turn, flag top bit set and clear, odd placeholders",
                 {22, true, false, false},
                 [](Transcript& t, const cg::RecordFormat& f) {
                   int i = 0;
                   for (unsigned bit = 0; bit < 4; ++bit) {
                     for (bool top : {true, false}) {
                       const std::uint32_t ticks = 0x5A4B3C2Du & ~(0xFFu << (8 * bit));
                       t.from_device(record(f, i++, ticks, 0, {top, static_cast<std::uint8_t>(0x11 + 0x22 * bit)}),
                                     10'000 * kUs);
                     }
                   }
                   t.from_device(record(f, i++, 0x00000000u), 10'000 * kUs);
                   t.from_device(record(f, i++, 0x01020304u, 0, {false, 1}), 10'000 * kUs);  // flag byte 00
                 }, nullptr});
  out.push_back({"tick_wrap", "the 32-bit tick count wraps between records 4 and 5", {18, true, true, false},
                 [](Transcript& t, const cg::RecordFormat& f) {
                   for (int i = 0; i < 10; ++i)
                     t.from_device(record(f, i, 0xFFFFFFFFu - 4 * kTicksPerRecord + i * kTicksPerRecord),
                                   10'000 * kUs);
                 }, nullptr});
  out.push_back({"hires_resync", "CyberGlove III 61-byte stream: garbage, a cut record, a bad 12-bit value",
                 {22, false, false, true},
                 [](Transcript& t, const cg::RecordFormat& f) {
                   t.from_device({'0', '9', ':', 0x0D, 0x0A, 0x00});
                   for (int i = 0; i < 9; ++i) {
                     Bytes r = record(f, i, 0);
                     if (i == 3) r.resize(40);
                     if (i == 6) r[20] = 0xF3;  // high byte of a value above 12 bits
                     t.from_device(r, 11'111 * kUs);
                   }
                 }, nullptr});
  Case silent{"never_answers", "a glove that never answers: the driver retries ?G, sends Ctrl-R, gives up",
              {22, true, true, false}, nullptr, nullptr, false};
  out.push_back(silent);
  return out;
}

bool write_case(const Case& c, const std::string& dir) {
  cg::EmulatorConfig cfg;
  cfg.sensors = c.format.hires ? 22 : c.format.sensors;
  cfg.hires = c.format.hires;
  Transcript t(cfg);
  auto& h = t.cap.header;
  h.set("device", "cyberglove");
  h.set("serial", "115200 8N1");
  h.set("sensors", std::to_string(c.format.sensors));
  h.set("timestamp", c.format.timestamp ? "1" : "0");
  h.set("status", c.format.status ? "1" : "0");
  h.set("hires", c.format.hires ? "1" : "0");
  h.set("case", c.what);
  h.set("generator", "tests/replay/cyberglove/fixture_writer.cpp");
  if (c.before) c.before(t);
  if (!c.answers) {
    never_answers(t);
  } else {
    startup(t, c.format);
    c.stream(t, c.format);
  }
  const std::string path = dir + "/" + c.name + ".cap";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << tr::format_capture_header(t.cap.header);
  for (const auto& chunk : t.cap.chunks) out << tr::format_capture_chunk(chunk);
  if (!out) {
    std::cerr << path << ": write failed\n";
    return false;
  }
  std::cout << path << "\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: cyberglove_fixture_writer OUTPUT_DIR\n";
    return 2;
  }
  for (const auto& c : cases()) {
    if (!write_case(c, argv[1])) return 1;
  }
  return 0;
}
