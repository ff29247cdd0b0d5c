// `graspctl monitor --device cyberglove --port PATH [--seconds N]`: a live view of the glove (per-sensor bars,
// rate, health counters) on a terminal; plain periodic lines when stdout is not a terminal.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "drivers/cyberglove/driver.hpp"
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/cyberglove_commands.hpp"
#include "tools/graspctl/cyberglove_live.hpp"

namespace graspd::tools {

namespace cg = drivers::cyberglove;
using cyberglove_cli::fail;

namespace {

struct MonitorArgs {
  std::string device;
  std::string port;
  double seconds = 0.0;
  double rate_hz = 100.0;
  bool hires = false;
};

// Wire order names (docs/device-cyberglove.md "Sensor order"), 22-sensor glove.
constexpr const char* kNames22[] = {"thumb rot", "thumb MCP", "thumb IP", "thumb abd", "index MCP", "index PIP",
                                    "index DIP", "middle MCP", "middle PIP", "middle DIP", "mid-idx abd",
                                    "ring MCP", "ring PIP", "ring DIP", "ring-mid abd", "pinkie MCP",
                                    "pinkie PIP", "pinkie DIP", "pinkie-ring", "palm arch", "wrist pitch",
                                    "wrist yaw"};
constexpr const char* kNames18[] = {"thumb rot", "thumb MCP", "thumb IP", "thumb abd", "index MCP", "index PIP",
                                    "middle MCP", "middle PIP", "mid-idx abd", "ring MCP", "ring PIP",
                                    "ring-mid abd", "pinkie MCP", "pinkie PIP", "pinkie-ring", "palm arch",
                                    "wrist pitch", "wrist yaw"};

std::string health_line(const cg::Driver& d) {
  const auto& h = d.health();
  std::ostringstream s;
  s << "records=" << h.records << " rate_hz=" << static_cast<int>(h.rate_hz + 0.5) << " resyncs=" << h.resyncs
    << " bad_records=" << h.bad_records << " discarded_bytes=" << h.discarded_bytes << " errors=" << h.errors
    << " reconnects=" << h.reconnects;
  return s.str();
}

void draw_terminal(const cg::Driver& d, const cg::GloveSample& s) {
  const auto& info = d.info();
  const double top = info.format.hires ? 4095.0 : 255.0;
  std::ostringstream o;
  o << "\x1b[H\x1b[2J" << "CyberGlove on " << d.port() << "  " << (info.right_hand ? "right" : "left") << " hand, "
    << info.sensors_in_glove << " sensors, " << info.format.sensors << " reported\n" << health_line(d) << "\n\n";
  for (std::size_t i = 0; i < s.record.count; ++i) {
    const char* name = s.record.count == 22 ? kNames22[i] : (s.record.count == 18 ? kNames18[i] : "sensor");
    const int width = static_cast<int>(40.0 * s.record.raw[i] / top + 0.5);
    char label[32];
    std::snprintf(label, sizeof label, "%2zu %-13s %4u ", i, name, static_cast<unsigned>(s.record.raw[i]));
    o << label << std::string(static_cast<std::size_t>(width), '#') << "\n";
  }
  if (s.record.error != 0) o << "\nlast record error: e" << s.record.error << "\n";
  std::cout << o.str() << std::flush;
}

void run_monitor(const MonitorArgs& args) {
  cg::DriverConfig config;
  config.rate_hz = args.rate_hz;
  config.hires = args.hires;
  cg::Driver driver(cyberglove_cli::serial_opener(args.port), config);
  cyberglove_cli::install_stop_signals();
  if (auto s = driver.start(); !s) fail("monitor: " + s.error().message);
  const bool tty = stdout_is_terminal();
  const core::Nanos t0 = core::monotonic_now_ns();
  const core::Nanos end = args.seconds > 0 ? t0 + static_cast<core::Nanos>(args.seconds * 1e9)
                                           : std::numeric_limits<core::Nanos>::max();
  const core::Nanos every = tty ? 100 * core::kNsPerMs : core::kNsPerSec;
  core::Nanos next_draw = t0 + every;
  std::optional<cg::GloveSample> last;
  while (!cyberglove_cli::stop_requested().load() && core::monotonic_now_ns() < end) {
    auto r = driver.next_sample(std::min<core::Nanos>(50 * core::kNsPerMs, end - core::monotonic_now_ns()));
    if (!r) fail("monitor: " + r.error().message);
    if (*r) last = **r;
    const core::Nanos now = core::monotonic_now_ns();
    if (now < next_draw || !last) continue;
    next_draw = now + every;
    if (tty) {
      draw_terminal(driver, *last);
    } else {
      std::cout << "t_s=" << (now - t0) / core::kNsPerMs / 1000.0 << " " << health_line(driver) << " raw=";
      for (std::size_t i = 0; i < last->record.count; ++i) std::cout << (i ? "," : "") << last->record.raw[i];
      std::cout << std::endl;
    }
  }
  driver.stop();
  std::cout << "final " << health_line(driver) << std::endl;
}

}  // namespace

void add_cyberglove_monitor_command(CLI::App& app) {
  auto args = std::make_shared<MonitorArgs>();
  auto* cmd = app.add_subcommand("monitor", "Live view of a device: per-sensor bars, rate and health counters "
                                            "(plain lines once a second when stdout is not a terminal)");
  cmd->add_option("--device", args->device, "Device family")->required()->check(CLI::IsMember({"cyberglove"}));
  cmd->add_option("--port", args->port, "Serial port (tty or pty slave)")->required();
  cmd->add_option("--seconds", args->seconds, "Stop after this many seconds (0 = until Ctrl-C)")->capture_default_str();
  cmd->add_option("--rate", args->rate_hz, "cyberglove: sample rate to set (T)")->capture_default_str();
  cmd->add_flag("--hires", args->hires, "cyberglove: CyberGlove III high-resolution USB stream");
  cmd->callback([args] { run_monitor(*args); });
}

}  // namespace graspd::tools
