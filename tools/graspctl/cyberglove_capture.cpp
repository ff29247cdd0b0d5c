// `graspctl capture --device cyberglove --port PATH -o FILE [--seconds N]`: runs the driver over a recording
// transport, so the capture holds both directions with host times and a header with the options in effect.
#include <time.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "drivers/cyberglove/driver.hpp"
#include "drivers/cyberglove/record_json.hpp"
#include "drivers/transport/capture_writer.hpp"
#include "drivers/transport/serial.hpp"
#include "tools/graspctl/cyberglove_commands.hpp"
#include "tools/graspctl/cyberglove_live.hpp"

namespace graspd::tools {

namespace cg = drivers::cyberglove;
namespace tr = drivers::transport;
using cyberglove_cli::fail;

namespace {

struct CaptureArgs {
  std::string device;
  std::string port;
  std::string output;
  double seconds = 0.0;
  double rate_hz = 100.0;
  bool hires = false;
};

// A serial port whose traffic is logged into a writer that outlives it (one capture across reconnects).
class RecordedPort final : public tr::ByteTransport {
 public:
  RecordedPort(std::unique_ptr<tr::ByteTransport> port, tr::CaptureWriter& writer)
      : port_(std::move(port)), rec_(*port_, writer) {}
  const std::string& name() const override { return rec_.name(); }
  tr::IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override {
    return rec_.read_some(into, timeout_ns);
  }
  tr::IoResult write_all(std::span<const std::uint8_t> bytes) override { return rec_.write_all(bytes); }
  void discard_input() override { rec_.discard_input(); }
  int native_handle() const override { return rec_.native_handle(); }

 private:
  std::unique_ptr<tr::ByteTransport> port_;
  tr::RecordingTransport rec_;
};

// The header is written when the file opens; the sensor count is known only after ?N: rewrite it then.
void patch_header(const std::string& path, const cg::RecordFormat& f) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  auto cap = tr::parse_capture(text.str());
  if (!cap) fail("capture: " + path + ": re-reading to set the header: " + cap.error().message);
  cap->header.set("sensors", std::to_string(f.sensors));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << tr::format_capture_header(cap->header);
    for (const auto& c : cap->chunks) out << tr::format_capture_chunk(c);
    if (!out) fail("capture: " + tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("capture: rename " + tmp + " to " + path + " failed");
}

void run_capture(const CaptureArgs& args) {
  tr::CaptureHeader header;
  header.set("device", "cyberglove");
  header.set("serial", "115200 8N1");
  header.set("port", args.port);
  header.set("sensors", "22");
  header.set("timestamp", args.hires ? "0" : "1");
  header.set("status", args.hires ? "0" : "1");
  header.set("hires", args.hires ? "1" : "0");
  if (args.hires) header.set("multiplier", std::to_string(cg::DriverConfig{}.hires_multiplier));  // time code
  // Both clocks at the start: `graspctl fuse` lines a wall-clock candump log up with this capture through them.
  timespec wall{};
  ::clock_gettime(CLOCK_REALTIME, &wall);
  header.set("host_start_ns", std::to_string(core::monotonic_now_ns()));
  const core::Nanos wall_ns = static_cast<core::Nanos>(wall.tv_sec) * core::kNsPerSec + wall.tv_nsec;
  header.set("start_realtime_ns", std::to_string(wall_ns));
  auto writer = tr::CaptureWriter::open(args.output, header);
  if (!writer) fail("capture: " + writer.error().message);
  tr::CaptureWriter& w = **writer;
  cg::DriverConfig config;
  config.rate_hz = args.rate_hz;
  config.hires = args.hires;
  auto serial = cyberglove_cli::serial_opener(args.port);
  cg::Driver driver(
      [&]() -> core::Result<std::unique_ptr<tr::ByteTransport>> {
        auto port = serial();
        if (!port) return port.error();
        return std::unique_ptr<tr::ByteTransport>(std::make_unique<RecordedPort>(std::move(port.value()), w));
      },
      config);
  cyberglove_cli::install_stop_signals();
  if (auto s = driver.start(); !s) fail("capture: " + s.error().message);
  const core::Nanos end = args.seconds > 0 ? core::monotonic_now_ns() + static_cast<core::Nanos>(args.seconds * 1e9)
                                           : std::numeric_limits<core::Nanos>::max();
  std::string problem;
  while (!cyberglove_cli::stop_requested().load() && core::monotonic_now_ns() < end) {
    auto r = driver.next_sample(std::min<core::Nanos>(100 * core::kNsPerMs, end - core::monotonic_now_ns()));
    if (!r) {
      problem = r.error().message;
      break;
    }
  }
  driver.stop();
  if (auto s = w.close(); !s) fail("capture: " + s.error().message);
  patch_header(args.output, driver.info().format);
  std::cerr << cg::totals_json(driver.decoder_counters()) << "\n";
  if (!problem.empty()) fail("capture: " + problem + " (capture kept in " + args.output + ")");
}

}  // namespace

void add_cyberglove_capture_command(CLI::App& app) {
  auto args = std::make_shared<CaptureArgs>();
  auto* cmd = app.add_subcommand("capture", "Record a device's traffic both ways (graspd capture file) while the "
                                            "driver runs the start-up sequence and streams");
  cmd->add_option("--device", args->device, "Device family")->required()->check(CLI::IsMember({"cyberglove"}));
  cmd->add_option("--port", args->port, "Serial port (tty or pty slave)")->required();
  cmd->add_option("-o,--output", args->output, "Capture file to write")->required();
  cmd->add_option("--seconds", args->seconds, "Stop after this many seconds (0 = until Ctrl-C)")->capture_default_str();
  cmd->add_option("--rate", args->rate_hz, "cyberglove: sample rate to set (T)")->capture_default_str();
  cmd->add_flag("--hires", args->hires, "cyberglove: CyberGlove III high-resolution USB stream");
  cmd->callback([args] { run_capture(*args); });
}

}  // namespace graspd::tools
