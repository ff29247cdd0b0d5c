// graspctl calibrate: guides the operator through the null pose, the flat hand and the fist against the live (or
// emulated) glove and exoskeleton, averages the raw values of each pose, and writes the subject file.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "core/hand_model.hpp"
#include "core/subject.hpp"
#include "tools/graspctl/cmd_fusion_live.hpp"
#include "tools/graspctl/commands.hpp"

namespace graspd::tools {
namespace {

using core::Nanos;

struct CalibrateArgs {
  std::string subject;                // output
  std::optional<std::string> from;    // template: segment lengths, channel map, gains kept
  std::string id = "S01";
  std::string hand = "right";
  std::string glove_port, exo_port;
  double seconds = 2.0;
  bool yes = false;                   // do not wait for Enter between poses
};

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "graspctl calibrate: " << message << "\n";
  throw CLI::RuntimeError(1);
}

// A subject with the documented defaults (DESIGN.md's example) for what the poses do not measure.
core::Subject default_subject(const CalibrateArgs& a) {
  core::Subject s;
  s.id = a.id;
  s.hand = a.hand == "left" ? core::Hand::left : core::Hand::right;
  s.arm.shoulder_m = {0.0, 0.0, 1.40};
  return s;
}

struct PoseMean {
  std::vector<double> glove, exo;
  std::size_t glove_n = 0, exo_n = 0;
};

// Collects `seconds` of samples and averages each sensor / channel.
PoseMean collect(LiveDevices& devices, double seconds) {
  PoseMean m;
  std::vector<core::GloveSample> gs;
  std::vector<core::ExoSample> es;
  devices.take(gs, es);  // drop what arrived before the pose was held
  gs.clear();
  es.clear();
  const Nanos end = core::monotonic_now_ns() + static_cast<Nanos>(seconds * 1e9);
  while (!devices.stopping() && core::monotonic_now_ns() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    devices.take(gs, es);
  }
  for (const core::GloveSample& g : gs) {
    if (m.glove.empty()) m.glove.assign(g.sensors, 0.0);
    if (g.sensors != m.glove.size()) continue;
    for (std::size_t i = 0; i < g.sensors; ++i) m.glove[i] += g.raw[i];
    ++m.glove_n;
  }
  for (const core::ExoSample& e : es) {
    if (m.exo.empty()) m.exo.assign(e.channels, 0.0);
    if (e.channels != m.exo.size()) continue;
    for (std::size_t i = 0; i < e.channels; ++i) m.exo[i] += e.raw[i];
    ++m.exo_n;
  }
  for (double& v : m.glove) v /= static_cast<double>(std::max<std::size_t>(m.glove_n, 1));
  for (double& v : m.exo) v /= static_cast<double>(std::max<std::size_t>(m.exo_n, 1));
  return m;
}

PoseMean pose(LiveDevices& devices, const CalibrateArgs& a, const char* name, const char* instruction) {
  std::cerr << "calibrate: " << name << ": " << instruction;
  if (a.yes) {
    std::cerr << "\n";
  } else {
    std::cerr << " Press Enter when held.\n";
    std::string line;
    std::getline(std::cin, line);
  }
  PoseMean m = collect(devices, a.seconds);
  if (!devices.error().empty()) fail(devices.error());
  if (m.glove_n == 0) fail(std::string(name) + ": no glove records from " + a.glove_port + " in " +
                           std::to_string(a.seconds) + " s");
  if (m.exo_n == 0) fail(std::string(name) + ": no exoskeleton frames from " + a.exo_port);
  std::cerr << "calibrate: " << name << ": " << m.glove_n << " glove records, " << m.exo_n << " exoskeleton frames\n";
  return m;
}

void apply(core::Subject& s, const PoseMean& null_pose, const PoseMean& flat, const PoseMean& fist) {
  s.exo.offset = null_pose.exo;
  s.exo.gain_deg.resize(s.exo.offset.size(), 0.088);  // 12-bit over 360°, gypsy-protocol.md's nominal
  s.glove.sensors = flat.glove.size();
  s.glove.flat_raw = flat.glove;
  s.glove.fist_raw = fist.glove;
  s.glove.offset = flat.glove;  // the flat hand defines 0 rad
  s.glove.gain_rad.resize(s.glove.sensors, 0.01);  // ~2.5 rad over 255 counts unless the template has gains
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!(out << text) || !out.flush()) fail(tmp + ": cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail(path + ": rename from " + tmp + ": " + ec.message());
}

void run_calibrate(const CalibrateArgs& a) {
  core::Subject s = default_subject(a);
  if (a.from) {
    auto t = core::load_subject(*a.from);
    if (!t) fail("--from: " + t.error().message);
    s = *t;
  }
  LiveDevices devices(a.glove_port, a.exo_port);
  const PoseMean null_pose = pose(devices, a, "null pose", "stand straight, arm hanging straight down, palm to the thigh.");
  const PoseMean flat = pose(devices, a, "flat hand", "hold the hand flat, fingers straight and together.");
  const PoseMean fist = pose(devices, a, "fist", "make a tight fist.");
  devices.stop();
  apply(s, null_pose, flat, fist);
  if (auto st = core::validate_subject(s); !st) fail(st.error().message);
  if (auto m = core::HandModel::create(s); !m) fail(m.error().message + " (was the fist held?)");
  write_atomically(a.subject, core::format_subject(s));
  std::cerr << "calibrate: wrote " << a.subject << "\n";
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* cmd = app.add_subcommand("calibrate", "Measure the null pose, flat hand and fist on the live (or emulated) "
                                              "devices and write the subject file");
  cmd->add_option("--subject", a->subject, "Subject file to write (TOML)")->required();
  cmd->add_option("--glove-port", a->glove_port, "The CyberGlove's serial port (or an emulator's pty)")->required();
  cmd->add_option("--exo-port", a->exo_port, "The Gypsy's serial port (or an emulator's pty)")->required();
  cmd->add_option("--from", a->from, "Template subject file: segment lengths, channel map and gains are kept");
  cmd->add_option("--id", a->id, "Subject id (without --from)")->capture_default_str();
  cmd->add_option("--hand", a->hand, "Hand (without --from)")->check(CLI::IsMember({"right", "left"}))
      ->capture_default_str();
  cmd->add_option("--seconds", a->seconds, "Seconds averaged per pose")->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_flag("--yes", a->yes, "Do not wait for Enter before each pose (scripted runs)");
  cmd->footer("Writes exo.offset (null pose), glove.flat_raw and glove.offset (flat hand = 0 rad) and "
              "glove.fist_raw; gains and segment lengths come from --from, else 0.088 deg and 0.01 rad a count and "
              "DESIGN.md's example lengths. The file is written only when it validates and the fist differs from "
              "the flat hand.");
  cmd->callback([a] { run_calibrate(*a); });
}

}  // namespace graspd::tools
