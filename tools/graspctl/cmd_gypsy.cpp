// graspctl's gypsy commands: `decode --device gypsy` (raw bytes, capture files, candump logs, or the live driver)
// and the registration of `emulate gypsy` (gypsy_emulate.cpp).
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string_view>

#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/driver.hpp"
#include "drivers/gypsy/report.hpp"
#include "drivers/transport/can.hpp"
#include "drivers/transport/candump.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/serial.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/gypsy_cli.hpp"

namespace graspd::tools {

namespace gypsy_cli {

std::atomic<bool> g_stop{false};

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop.store(true); };
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

core::Result<std::uint32_t> parse_base_id(const std::string& text, const std::string& option) {
  try {
    std::size_t used = 0;
    const unsigned long v = std::stoul(text, &used, 0);
    if (used == text.size() && v + drivers::gypsy::kMaxCanGroups <= 0x7FF) return static_cast<std::uint32_t>(v);
  } catch (const std::exception&) {
  }
  return core::make_error(option + ": '" + text + "' is not an 11-bit CAN id (0x000..0x7F3, e.g. 0x300)");
}

DecodeExtras& decode_extras() {
  static DecodeExtras extras;
  return extras;
}

}  // namespace gypsy_cli

namespace {

namespace gy = drivers::gypsy;
namespace tp = drivers::transport;

int fail(const std::string& message) {
  std::cerr << "graspctl decode: " << message << "\n";
  return 1;
}

core::Result<std::string> read_input(const std::string& input) {
  if (input == "-") {
    std::string text((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
    return text;
  }
  std::FILE* f = std::fopen(input.c_str(), "rb");
  if (!f) return core::make_error(input + ": cannot open: " + std::strerror(errno), errno);
  std::string text;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  return text;
}

// The value of a `# key: value` comment line of a candump log, if any.
std::optional<std::string> comment_value(std::string_view text, std::string_view key) {
  std::istringstream in{std::string(text)};
  const std::string prefix = "# " + std::string(key) + ":";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) {
      const auto v = line.substr(prefix.size());
      const auto b = v.find_first_not_of(' ');
      return b == std::string::npos ? std::string() : v.substr(b);
    }
  }
  return std::nullopt;
}

core::Result<gy::CanConfig> can_config(std::string_view text, const std::vector<tp::CandumpEntry>& entries,
                                       const std::string& where) {
  gy::CanConfig cfg;
  const auto& extras = gypsy_cli::decode_extras();
  if (auto base = extras.can_base_id ? extras.can_base_id : comment_value(text, "base_id")) {
    auto id = gypsy_cli::parse_base_id(*base, extras.can_base_id ? "--can-base-id" : where + ": # base_id");
    if (!id) return id.error();
    cfg.base_id = id.value();
  }
  if (extras.can_channels) {
    cfg.channels = *extras.can_channels;
  } else if (auto ch = comment_value(text, "channels")) {
    char* end = nullptr;
    const long n = std::strtol(ch->c_str(), &end, 10);
    if (end == ch->c_str() || *end != '\0' || n < 1 || n > gy::kMaxChannels) {
      return core::make_error(where + ": # channels: '" + *ch + "' is not 1..48");
    }
    cfg.channels = static_cast<int>(n);
  } else {
    int groups = 0;
    for (const auto& e : entries) {
      const auto& f = e.frame;
      if (!f.extended && f.id > cfg.base_id && f.id <= cfg.base_id + gy::kMaxCanGroups) {
        groups = std::max(groups, static_cast<int>(f.id - cfg.base_id));
      }
    }
    cfg.channels = std::max(1, 4 * groups);
    std::cerr << "graspctl decode: " << where << ": no --can-channels and no '# channels:' line; assuming "
              << cfg.channels << " channels from the groups present\n";
  }
  return cfg;
}

int decode_can_text(const std::string& text, const std::string& where) {
  auto entries = tp::parse_candump(text);
  if (!entries) return fail(where + ": " + entries.error().message);
  auto cfg = can_config(text, entries.value(), where);
  if (!cfg) return fail(cfg.error().message);
  gy::CanReassembler reasm(cfg.value());
  gy::Frame f;
  std::string out;
  for (const tp::CandumpEntry& e : entries.value()) {
    gy::CanRecord rec{e.frame.id, e.frame.extended, std::min<std::uint8_t>(e.frame.dlc, 8), e.frame.data};
    if (reasm.feed(rec, f).frame) out += gy::frame_json(f) + "\n";
  }
  reasm.finish();
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  const gy::CanStats& s = reasm.stats();
  std::cerr << gy::totals_json(s.frames, s.discarded_bytes, s.bad_frames, reasm.counters().gaps) << "\n";
  return 0;
}

int decode_serial_bytes(std::span<const std::uint8_t> bytes) {
  gy::SerialDecoder dec;
  std::string out;
  dec.feed(bytes, [&](const gy::Frame& f, std::uint32_t) { out += gy::frame_json(f) + "\n"; });
  dec.finish();
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  const gy::SerialStats& s = dec.stats();
  std::cerr << gy::totals_json(s.frames, s.discarded_bytes, s.bad_frames, dec.counters().gaps) << "\n";
  return 0;
}

int decode_file(const DecodeArgs& args) {
  const std::string where = args.input == "-" ? std::string("stdin") : args.input;
  auto text = read_input(args.input);
  if (!text) return fail(text.error().message);
  if (args.can) return decode_can_text(text.value(), where);
  const auto* data = reinterpret_cast<const std::uint8_t*>(text.value().data());
  const std::span<const std::uint8_t> bytes(data, text.value().size());
  if (!tp::looks_like_capture(bytes)) return decode_serial_bytes(bytes);
  auto cap = tp::parse_capture(text.value());
  if (!cap) return fail(where + ": " + cap.error().message);
  if (auto dev = cap.value().header.get("device"); dev && *dev != "gypsy") {
    return fail(where + ": capture is of device '" + *dev + "', not gypsy");
  }
  const std::vector<std::uint8_t> dev_bytes = cap.value().device_bytes();
  return decode_serial_bytes(dev_bytes);
}

// The end of a live run: why nothing came, then the totals. A port that never opened fails the run.
int report_live(const DecodeArgs& args, const gy::Health& h, bool opened, const std::string& open_error) {
  if (!opened) {
    // The transport's words already say the port, the step and the reason: add only the device and the count.
    std::cerr << "graspctl decode: gypsy: "
              << (open_error.empty() ? *args.port + ": never opened (no attempt finished)"
                                     : open_error + " (never opened, " + std::to_string(h.open_failures) +
                                           " attempts)")
              << "\n";
  } else if (h.frames == 0 && !h.last_error.empty()) {
    std::cerr << "graspctl decode: " << h.last_error << "\n";
  }
  std::cerr << gy::health_json(h, true) << "\n";  // the totals stay the last stderr line
  return opened ? 0 : 1;
}

int decode_live(const DecodeArgs& args) {
  const std::string port = *args.port;
  gy::DriverConfig cfg;
  std::unique_ptr<gy::Driver> driver;
  // The transport's own words for the last failed open ("PORT: CALL: REASON"), for the one final message.
  auto open_error = std::make_shared<std::string>();
  if (args.can) {
    const auto& extras = gypsy_cli::decode_extras();
    if (extras.can_channels) cfg.can.channels = *extras.can_channels;
    if (extras.can_base_id) {
      auto id = gypsy_cli::parse_base_id(*extras.can_base_id, "--can-base-id");
      if (!id) return fail(id.error().message);
      cfg.can.base_id = id.value();
    }
    const std::uint32_t base = cfg.can.base_id;
    driver = gy::Driver::can(port, [port, base, open_error]() -> core::Result<std::unique_ptr<tp::CanTransport>> {
      std::vector<tp::CanFilter> filters;
      for (std::uint32_t k = 0; k <= gy::kMaxCanGroups; ++k) filters.push_back({base + k, 0x7FF, false});
      auto r = tp::SocketCanTransport::open(port, filters);
      if (!r) *open_error = r.error().message;
      if (!r) return r.error();
      return std::unique_ptr<tp::CanTransport>(std::move(r.value()));
    }, cfg);
  } else {
    driver = gy::Driver::serial(port, [port, open_error]() -> core::Result<std::unique_ptr<tp::ByteTransport>> {
      auto r = tp::SerialPort::open(port, tp::SerialConfig{});
      if (!r) *open_error = r.error().message;
      if (!r) return r.error();
      return std::unique_ptr<tp::ByteTransport>(std::move(r.value()));
    }, cfg);
  }
  gypsy_cli::install_stop_handlers();
  const core::Nanos end = args.seconds > 0 ? core::monotonic_now_ns() + static_cast<core::Nanos>(args.seconds * 1e9)
                                           : INT64_MAX;
  auto sink = [](const core::ExoSample& s) {
    const std::string line = gy::sample_json(s, true) + "\n";
    std::fwrite(line.data(), 1, line.size(), stdout);
    std::fflush(stdout);
  };
  bool opened = false;  // the driver retries a failed open; a port that never opened is a failed run
  while (!gypsy_cli::g_stop.load() && core::monotonic_now_ns() < end) {
    driver->poll_once(sink);
    opened = opened || driver->health().state != gy::LinkState::closed || driver->health().frames > 0;
  }
  driver->close();
  return report_live(args, driver->health(), opened, *open_error);
}

void extend_decode(CLI::App& app) {
  const auto found = app.get_subcommands([](const CLI::App* a) { return a->get_name() == "decode"; });
  if (found.empty()) return;
  CLI::App* decode = const_cast<CLI::App*>(found.front());
  auto& extras = gypsy_cli::decode_extras();
  decode->add_option("--can-channels", extras.can_channels,
                     "gypsy --can: channels per frame, 1..48 (default: the log's '# channels:' line, else 4 x the "
                     "groups present; live: 18)")
      ->check(CLI::Range(1, gy::kMaxChannels));
  decode->add_option("--can-base-id", extras.can_base_id,
                     "gypsy --can: CAN id of the sync frame (default: the log's '# base_id:' line, else 0x300)");
  const std::string old = decode->get_footer();
  decode->footer(old + (old.empty() ? "" : "\n") +
                 "gypsy: one {\"counter\",\"flags\",\"channels\",\"gyro\"} object per frame; gyro is null when the "
                 "frame has no gyro block, else the three raw int16 values (x, y, z) in units of 0.01 deg/s. With "
                 "--port (a serial port, or with --can a CAN interface) the live driver runs and each object also "
                 "has device_ns and host_ns. The last stderr line is {\"frames\",\"discarded_bytes\","
                 "\"bad_frames\",\"gaps\"} (live: plus lost_frames, reconnects, rate_hz). Input: raw bytes, a "
                 "capture file ('# device: gypsy'), or with --can a candump log.");
}

}  // namespace

int decode_gypsy(const DecodeArgs& args) { return args.port ? decode_live(args) : decode_file(args); }

void add_gypsy_commands(CLI::App& app, CLI::App& emulate) {
  extend_decode(app);
  gypsy_cli::add_emulate_gypsy(emulate);
}

}  // namespace graspd::tools
