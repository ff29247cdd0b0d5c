// graspctl calibrate: guides the operator through the null pose, the flat hand and the fist against the live (or
// emulated) glove and exoskeleton, averages the raw values of each pose (after a settling time, refusing a pose
// that was not held still), and writes the subject file.
#include <algorithm>
#include <chrono>
#include <cmath>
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
  double settle_s = -1.0;             // < 0: 1 s with --yes, 0 after Enter
  bool yes = false;                   // do not wait for Enter between poses
};

// A pose is held when no glove sensor / exoskeleton channel moves more than this over the averaging window.
constexpr double kMaxGloveSpread = 6.0;   // counts (8-bit)
constexpr double kMaxExoSpread = 24.0;    // counts (12-bit, ~2°)
// The fist differs from the flat hand by at least this, mean over the glove's sensors.
constexpr double kMinFistDifference = 10.0;

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "graspctl calibrate: " << message << "\n";
  throw CLI::RuntimeError(1);
}

// A subject with the documented defaults (docs/subject-file.md's example) for what the poses do not measure.
core::Subject default_subject(const CalibrateArgs& a) {
  core::Subject s;
  s.id = a.id;
  s.hand = a.hand == "left" ? core::Hand::left : core::Hand::right;
  s.arm.shoulder_m = {0.0, 0.0, 1.40};
  return s;
}

struct PoseMean {
  std::vector<double> glove, exo;
  std::vector<double> glove_lo, glove_hi, exo_lo, exo_hi;  // range of each sensor / channel in the window
  std::size_t glove_n = 0, exo_n = 0;
};

template <typename Raw>
void accumulate(std::vector<double>& sum, std::vector<double>& lo, std::vector<double>& hi, const Raw& raw,
                std::size_t n) {
  if (sum.empty()) sum.assign(n, 0.0), lo.assign(n, 1e300), hi.assign(n, -1e300);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = raw[i];
    sum[i] += v;
    lo[i] = std::min(lo[i], v);
    hi[i] = std::max(hi[i], v);
  }
}

// The sensor / channel that moved most, and by how much.
std::pair<std::size_t, double> widest(const std::vector<double>& lo, const std::vector<double>& hi) {
  std::pair<std::size_t, double> w{0, 0.0};
  for (std::size_t i = 0; i < lo.size(); ++i) {
    if (hi[i] - lo[i] > w.second) w = {i, hi[i] - lo[i]};
  }
  return w;
}

// Collects `seconds` of samples and averages each sensor / channel.
PoseMean collect(DeviceSamples& devices, double seconds) {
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
    if (!m.glove.empty() && g.sensors != m.glove.size()) continue;
    accumulate(m.glove, m.glove_lo, m.glove_hi, g.raw, g.sensors);
    ++m.glove_n;
  }
  for (const core::ExoSample& e : es) {
    if (!m.exo.empty() && e.channels != m.exo.size()) continue;
    accumulate(m.exo, m.exo_lo, m.exo_hi, e.raw, e.channels);
    ++m.exo_n;
  }
  for (double& v : m.glove) v /= static_cast<double>(std::max<std::size_t>(m.glove_n, 1));
  for (double& v : m.exo) v /= static_cast<double>(std::max<std::size_t>(m.exo_n, 1));
  return m;
}

std::string counts(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

// Refuses a pose that moved while it was averaged, naming the pose, the device and the sensor / channel.
void check_still(const PoseMean& m, const CalibrateArgs& a, const std::string& name) {
  if (const auto [i, spread] = widest(m.glove_lo, m.glove_hi); spread > kMaxGloveSpread) {
    fail(name + ": the glove on " + a.glove_port + " moved while the pose was averaged (sensor " + std::to_string(i) +
         " spanned " + counts(spread) + " counts, at most " + counts(kMaxGloveSpread) + "): hold the pose still");
  }
  if (const auto [c, spread] = widest(m.exo_lo, m.exo_hi); spread > kMaxExoSpread) {
    fail(name + ": the exoskeleton on " + a.exo_port + " moved while the pose was averaged (channel " +
         std::to_string(c) + " spanned " + counts(spread) + " counts, at most " + counts(kMaxExoSpread) +
         "): hold the pose still");
  }
}

PoseMean pose(DeviceSamples& devices, const CalibrateArgs& a, const std::string& name, const char* instruction) {
  std::cerr << "calibrate: " << name << ": " << instruction;
  if (a.yes) {
    std::cerr << std::endl;
  } else {
    std::cerr << " Press Enter when held." << std::endl;
    std::string line;
    std::getline(std::cin, line);
  }
  const double settle_s = a.settle_s >= 0.0 ? a.settle_s : (a.yes ? 1.0 : 0.0);
  const Nanos settle_end = core::monotonic_now_ns() + static_cast<Nanos>(settle_s * 1e9);
  while (!devices.stopping() && core::monotonic_now_ns() < settle_end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  PoseMean m = collect(devices, a.seconds);
  if (!devices.error().empty()) fail(name + ": " + devices.error());
  const std::string window = " in " + counts(a.seconds * 1000.0) + " ms";
  if (m.glove_n == 0) fail(name + ": no glove records from " + a.glove_port + window);
  if (m.exo_n == 0) fail(name + ": no exoskeleton frames from " + a.exo_port + window);
  check_still(m, a, name);
  std::cerr << "calibrate: " << name << ": " << m.glove_n << " glove records, " << m.exo_n << " exoskeleton frames\n";
  return m;
}

// The measured poses against what the template (or the defaults) expect: same sensor and channel counts, a fist
// that is not the flat hand. Errors name the pose and the device.
void check_poses(const core::Subject& s, bool from_template, const CalibrateArgs& a, const PoseMean& null_pose,
                 const PoseMean& flat, const PoseMean& fist) {
  if (flat.glove.size() != fist.glove.size()) {
    fail("fist: the glove on " + a.glove_port + " sent " + std::to_string(fist.glove.size()) + " sensors, " +
         std::to_string(flat.glove.size()) + " in the flat hand");
  }
  if (from_template && flat.glove.size() != s.glove.sensors) {
    fail("flat hand: the glove on " + a.glove_port + " has " + std::to_string(flat.glove.size()) + " sensors, --from " +
         *a.from + " says glove.sensors = " + std::to_string(s.glove.sensors));
  }
  if (from_template && null_pose.exo.size() != s.exo.channels()) {
    fail("null pose: the exoskeleton on " + a.exo_port + " sends " + std::to_string(null_pose.exo.size()) +
         " channels, --from " + *a.from + " has " + std::to_string(s.exo.channels()) + " in exo.offset");
  }
  double diff = 0.0;
  for (std::size_t i = 0; i < flat.glove.size(); ++i) diff += std::fabs(fist.glove[i] - flat.glove[i]);
  diff /= static_cast<double>(std::max<std::size_t>(flat.glove.size(), 1));
  if (diff < kMinFistDifference) {
    fail("fist: the glove on " + a.glove_port + " read like the flat hand (mean difference " + counts(diff) +
         " counts, at least " + counts(kMinFistDifference) + " expected): was the fist held?");
  }
}

// Writes the measured poses into s. With a template, the flat hand keeps the template's joint angles (an abducted
// thumb is not 0 rad): offset = flat − (template flat_raw − template offset); without one the flat hand is 0 rad.
void apply(core::Subject& s, bool from_template, const PoseMean& null_pose, const PoseMean& flat,
           const PoseMean& fist) {
  s.exo.offset = null_pose.exo;
  s.exo.gain_deg.resize(s.exo.offset.size(), 0.088);  // 12-bit over 360°, the nominal gain
  std::vector<double> offset = flat.glove;
  if (from_template) {
    for (std::size_t i = 0; i < offset.size(); ++i) offset[i] -= s.glove.flat_raw[i] - s.glove.offset[i];
  }
  s.glove.sensors = flat.glove.size();
  s.glove.flat_raw = flat.glove;
  s.glove.fist_raw = fist.glove;
  s.glove.offset = offset;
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
  DeviceSamples devices(a.glove_port, a.exo_port);
  const PoseMean null_pose =
      pose(devices, a, "null pose", "stand straight, arm hanging straight down, palm to the thigh.");
  const PoseMean flat = pose(devices, a, "flat hand", "hold the hand flat, fingers straight and together.");
  const PoseMean fist = pose(devices, a, "fist", "make a tight fist.");
  devices.stop();
  check_poses(s, a.from.has_value(), a, null_pose, flat, fist);
  apply(s, a.from.has_value(), null_pose, flat, fist);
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
  cmd->add_option("--settle", a->settle_s, "Seconds between a pose's prompt (or Enter) and its averaging "
                  "(default: 1 with --yes, else 0)")->check(CLI::Range(0.0, 60.0));
  cmd->footer("Writes exo.offset (null pose), glove.flat_raw, glove.fist_raw and glove.offset (the flat hand at "
              "--from's angles: offset = flat − (template flat_raw − offset); without --from the flat hand is 0 "
              "rad); gains and segment lengths come from --from, else 0.088 deg and 0.01 rad a count and "
              "docs/subject-file.md's example lengths. A pose is refused when a glove sensor moves more than 6 counts "
              "or an exoskeleton channel more than 24 while it is averaged; the file is written only when it validates "
              "and the fist differs from the flat hand by 10 counts or more (mean).");
  cmd->callback([a] { run_calibrate(*a); });
}

}  // namespace graspd::tools
