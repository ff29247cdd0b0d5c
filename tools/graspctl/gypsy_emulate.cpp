// `graspctl emulate gypsy`: the exoskeleton on a pty (and/or as a candump log), streaming frames at the rate.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "drivers/gypsy/channel_source.hpp"
#include "drivers/gypsy/emulator.hpp"
#include "drivers/transport/candump.hpp"
#include "drivers/transport/pty.hpp"
#include "tools/graspctl/gypsy_cli.hpp"

namespace graspd::tools::gypsy_cli {

namespace {

namespace gy = drivers::gypsy;
namespace tp = drivers::transport;

struct EmulateArgs {
  bool pty = false;
  int channels = 18;
  int rate_hz = 120;
  std::optional<std::string> candump;
  std::string interface = "can0";
  std::string can_base_id = "0x300";
  std::optional<std::string> motion;
  bool loop = false;
  bool gyro = false;
  double seconds = 0.0;
  int start_counter = 0;
};

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "graspctl emulate gypsy: " << message << "\n";
  throw CLI::RuntimeError(1);
}

std::unique_ptr<gy::ChannelSource> make_source(const EmulateArgs& a) {
  if (!a.motion) {
    if (a.channels < 7) fail("--channels " + std::to_string(a.channels) + ": the built-in arm motion needs 7 "
                             "(give a --motion file for fewer)");
    return std::make_unique<gy::ArmMotionSource>();
  }
  auto src = gy::JsonLinesSource::load(*a.motion, a.channels, a.loop);
  if (!src) fail("--motion: " + src.error().message);
  return std::move(src.value());
}

// Puts '# channels:' and '# base_id:' lines (read by `decode --can`) at the top of the finished log.
void prepend_comments(const std::string& path, const gy::EmulatorConfig& cfg) {
  std::ifstream in(path);
  std::stringstream body;
  body << in.rdbuf();
  in.close();
  std::ofstream out(path, std::ios::trunc);
  char base[16];
  std::snprintf(base, sizeof base, "0x%03X", cfg.can_base_id);
  out << "# graspd gypsy CAN frame set (graspctl emulate gypsy)\n# channels: " << cfg.channels << "\n# base_id: "
      << base << "\n" << body.str();
  if (!out) fail("--candump: " + path + ": rewriting with the header lines failed");
}

void run(const EmulateArgs& a) {
  if (!a.pty && !a.candump) fail("give --pty, --candump FILE, or both");
  if (!a.pty && a.seconds <= 0 && (!a.motion || a.loop)) {
    fail("--candump without --pty writes as fast as it can: it needs --seconds or a --motion file without --loop");
  }
  auto base = parse_base_id(a.can_base_id, "--can-base-id");
  if (!base) fail(base.error().message);
  std::unique_ptr<gy::ChannelSource> source = make_source(a);
  gy::EmulatorConfig cfg;
  cfg.channels = a.channels;
  cfg.rate_hz = a.rate_hz;
  cfg.gyro = a.gyro;
  cfg.first_counter = static_cast<std::uint16_t>(a.start_counter);
  cfg.can_base_id = base.value();
  gy::FrameGenerator gen(cfg, *source);

  std::unique_ptr<tp::PtyPair> pty;
  if (a.pty) {
    auto p = tp::PtyPair::open();
    if (!p) fail("pty: " + p.error().message);
    pty = std::move(p.value());
    // Nobody reading: give up on a frame after half a period rather than fall behind (bytes are lost, as on a
    // real line with the host not listening).
    pty->set_write_timeout_ns(core::kNsPerSec / a.rate_hz / 2);
    std::cout << pty->slave_path() << std::endl;  // first stdout line, flushed
  }
  std::unique_ptr<tp::CandumpWriter> writer;
  if (a.candump) {
    auto w = tp::CandumpWriter::open(*a.candump, a.interface);
    if (!w) fail("--candump: " + w.error().message);
    writer = std::move(w.value());
  }
  gy::EmulatorSinks sinks;
  sinks.serial = pty.get();
  if (writer) sinks.can = [&](const tp::CanFrame& f) { return writer->write(f); };
  gy::RunOptions opt;
  opt.realtime = a.pty;
  opt.duration_ns = static_cast<core::Nanos>(a.seconds * 1e9);
  install_stop_handlers();
  const gy::RunStats stats =
      gy::run_emulator(gen, sinks, opt, core::MonotonicClock::instance(), tp::thread_sleeper(), &g_stop);
  if (writer) {
    (void)writer->close();
    prepend_comments(*a.candump, cfg);
  }
  if (pty) pty->close_when_drained(200 * core::kNsPerMs);
  std::cerr << "graspctl emulate gypsy: " << stats.frames << " frames";
  if (stats.serial_write_failures) std::cerr << ", " << stats.serial_write_failures << " not taken by the pty";
  if (stats.can_write_failures) std::cerr << ", " << stats.can_write_failures << " CAN write failures";
  std::cerr << "\n";
  if (stats.can_write_failures) fail(stats.last_error);
}

}  // namespace

void add_emulate_gypsy(CLI::App& emulate) {
  auto a = std::make_shared<EmulateArgs>();
  auto* cmd = emulate.add_subcommand(
      "gypsy",
      "Emulate the Gypsy exoskeleton (raw frame v1 of docs/device-gypsy.md): streams frames continuously at the rate. "
      "--pty: on a new pty whose slave path is the first stdout line; --candump FILE: the same frames as a CAN "
      "candump log (with --pty: both, stamped with host CLOCK_MONOTONIC seconds; alone: written as fast as "
      "possible, stamped from 0 s at the nominal rate)");
  cmd->add_flag("--pty", a->pty, "Serve the serial stream on a pty (115200 8N1 framing; a pty ignores the baud)");
  cmd->add_option("--channels", a->channels, "Channels per frame (the arm uses 0..6)")
      ->check(CLI::Range(1, gy::kMaxChannels))->capture_default_str();
  cmd->add_option("--rate", a->rate_hz, "Frames per second")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--candump", a->candump, "Also (or, without --pty, only) write the CAN frame set to this log");
  cmd->add_option("--interface", a->interface, "Interface name in the candump log")->capture_default_str();
  cmd->add_option("--can-base-id", a->can_base_id, "CAN id of the sync frame; groups follow")->capture_default_str();
  cmd->add_option("--motion", a->motion,
                  "JSON-lines file: one array of --channels values 0..4095 per frame (or {\"channels\":[..],"
                  "\"contacts\":N,\"gyro\":[x,y,z]}); default: a built-in 4 s right-arm reach on channels 0..6, "
                  "the others at 2048");
  cmd->add_flag("--loop", a->loop, "Start the --motion file over at its end (default: stop)");
  cmd->add_flag("--gyro", a->gyro, "Serial frames carry the gyro block (flag bit4)");
  cmd->add_option("--seconds", a->seconds, "Stop after this many seconds of stream time (0 = until Ctrl-C or the "
                                           "end of the motion file)")->capture_default_str();
  cmd->add_option("--start-counter", a->start_counter, "Frame counter of the first frame")
      ->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->callback([a] { run(*a); });
}

}  // namespace graspd::tools::gypsy_cli
