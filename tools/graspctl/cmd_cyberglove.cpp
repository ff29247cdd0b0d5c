// graspctl's CyberGlove commands: `decode --device cyberglove` (file, capture, stdin or a live port) here;
// `emulate cyberglove`, `capture` and `monitor` are registered from cyberglove_*.cpp.
#include <cstdio>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/driver.hpp"
#include "drivers/cyberglove/record_json.hpp"
#include "drivers/transport/capture.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/cyberglove_commands.hpp"
#include "tools/graspctl/cyberglove_live.hpp"

namespace graspd::tools {

namespace cg = drivers::cyberglove;
namespace tr = drivers::transport;
using cyberglove_cli::fail;

namespace {

tr::Capture read_input(const std::string& input) {
  if (input != "-") {
    auto c = tr::load_capture_or_raw(input);
    if (!c) fail("decode: " + c.error().message);
    return std::move(c.value());
  }
  std::string text((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
  const auto* p = reinterpret_cast<const std::uint8_t*>(text.data());
  if (tr::looks_like_capture(std::span<const std::uint8_t>(p, std::min<std::size_t>(text.size(), 64)))) {
    auto c = tr::parse_capture(text);
    if (!c) fail("decode: stdin: " + c.error().message);
    return std::move(c.value());
  }
  tr::Capture raw;
  raw.chunks.push_back(tr::CaptureChunk{0, tr::Direction::from_device, {p, p + text.size()}, 0});
  return raw;
}

// Options: the capture header's when it has them, else the command line's.
cg::RecordFormat format_for(const tr::Capture& cap, const DecodeArgs& args, const std::string& input) {
  cg::RecordFormat f{args.sensors, args.timestamp, args.status, args.hires};
  auto flag = [&](const char* key, bool& into) {
    if (const auto v = cap.header.get_int(key)) into = *v != 0;
  };
  if (const auto n = cap.header.get_int("sensors")) f.sensors = static_cast<int>(*n);
  flag("timestamp", f.timestamp);
  flag("status", f.status);
  flag("hires", f.hires);
  if (f.hires) f.sensors = static_cast<int>(cg::kHiresSensors);
  if (f.sensors < 1 || f.sensors > static_cast<int>(cg::kMaxSensors)) {
    fail("decode: " + input + ": header key sensors: " + std::to_string(f.sensors) + " is not 1..24");
  }
  return f;
}

void print_record(const cg::Record& r, const std::optional<cyberglove_cli::GloveCalibration>& cal) {
  const std::vector<double> angles = cal ? cal->angles(r) : std::vector<double>{};
  std::cout << cg::record_json(r, angles) << "\n";
}

std::optional<cyberglove_cli::GloveCalibration> calibration_for(const DecodeArgs& args, int sensors) {
  if (!args.calibration) return std::nullopt;
  auto cal = cyberglove_cli::load_glove_calibration(*args.calibration);
  if (!cal) fail("decode: --calibration: " + cal.error().message);
  if (static_cast<int>(cal->offset.size()) != sensors) {
    fail("decode: --calibration " + *args.calibration + ": glove.offset has " + std::to_string(cal->offset.size()) +
         " sensors, the records have " + std::to_string(sensors));
  }
  return std::move(cal.value());
}

int decode_file(const DecodeArgs& args) {
  const tr::Capture cap = read_input(args.input);
  const cg::RecordFormat format = format_for(cap, args, args.input);
  const auto cal = calibration_for(args, format.sensors);
  cg::Decoder dec(format);
  cg::Event ev;
  for (const auto& chunk : cap.chunks) {
    if (chunk.dir == tr::Direction::to_device) {  // a command: its reply is not garbage
      const auto e = cg::expectation_for_command(chunk.bytes);
      if (e.command == 0) {
        dec.expect_records();
      } else {
        dec.expect_reply(e.command, e.letter);
      }
      continue;
    }
    std::span<const std::uint8_t> in(chunk.bytes);
    while (true) {
      in = in.subspan(dec.next(in, ev));
      if (ev.kind == cg::EventKind::none) break;
      if (ev.kind == cg::EventKind::record) print_record(ev.record, cal);
      if (ev.kind == cg::EventKind::reply) dec.expect_records();
    }
  }
  dec.finish();
  std::cout.flush();
  std::cerr << cg::totals_json(dec.counters()) << "\n";
  return 0;
}

int decode_port(const DecodeArgs& args) {
  cyberglove_cli::install_stop_signals();
  cg::DriverConfig config;
  config.hires = args.hires;
  // A port that does not open: the transport's own words ("PORT: open: REASON") once, not under the driver's prefix.
  auto open_error = std::make_shared<std::string>();
  cg::Driver driver([open = cyberglove_cli::serial_opener(*args.port), open_error]() {
    auto port = open();
    if (!port) *open_error = port.error().message;
    return port;
  }, config);
  if (auto s = driver.start(); !s) {
    fail("decode: " + (open_error->empty() ? s.error().message : "cyberglove: " + *open_error));
  }
  const auto cal = calibration_for(args, driver.info().format.sensors);
  const core::Nanos end = args.seconds > 0 ? core::monotonic_now_ns() + static_cast<core::Nanos>(args.seconds * 1e9)
                                           : std::numeric_limits<core::Nanos>::max();
  int rc = 0;
  while (!cyberglove_cli::stop_requested().load() && core::monotonic_now_ns() < end) {
    auto r = driver.next_sample(std::min<core::Nanos>(100 * core::kNsPerMs, end - core::monotonic_now_ns()));
    if (!r) {
      std::cerr << "graspctl: decode: " << r.error().message << "\n";
      rc = 1;
      break;
    }
    if (*r) print_record((*r)->record, cal);
  }
  driver.stop();
  std::cout.flush();
  std::cerr << cg::totals_json(driver.decoder_counters()) << "\n";
  return rc;
}

}  // namespace

int decode_cyberglove(const DecodeArgs& args) { return args.port ? decode_port(args) : decode_file(args); }

void add_cyberglove_commands(CLI::App& app, CLI::App& emulate) {
  add_cyberglove_emulate_command(emulate);
  add_cyberglove_capture_command(app);
  add_cyberglove_monitor_command(app);
}

}  // namespace graspd::tools
