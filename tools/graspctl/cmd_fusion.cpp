// graspctl fuse: decode a glove capture and an exoskeleton capture (or candump log), fuse them on one timeline
// with a subject's calibration, and print one JSON object per fused frame.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/samples.hpp"
#include "core/subject.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/sample.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/sample.hpp"
#include "drivers/transport/candump.hpp"
#include "drivers/transport/capture.hpp"
#include "fusion/fuser.hpp"
#include "fusion/timeline.hpp"
#include "tools/graspctl/cmd_fusion_live.hpp"
#include "tools/graspctl/commands.hpp"

namespace graspd::tools {
namespace {

namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;
namespace tp = drivers::transport;
using core::Nanos;

struct FuseArgs {
  std::string subject;
  std::string glove;
  std::string exo;
  double max_delay_ms = 50.0;
  double max_extrapolation_ms = 20.0;
  std::string wrist = "glove";
  int exo_rate_hz = 120;
  std::optional<int> can_channels;
  std::string can_base_id = "0x300";
  LiveFuseArgs live;
};

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "graspctl fuse: " << message << "\n";
  throw CLI::RuntimeError(1);
}

struct Timed {
  Nanos host_ns = 0;
  bool glove = false;
  core::GloveSample g;
  core::ExoSample e;
};

// Absolute host time of the capture's start (`# host_start_ns:`), 0 when the capture has none.
Nanos host_start(const tp::Capture& cap) { return cap.header.get_int("host_start_ns").value_or(0); }

tp::Capture load_capture(const std::string& path, const char* device) {
  auto cap = tp::load_capture_or_raw(path);
  if (!cap) fail(cap.error().message);
  if (cap->header.keys.empty() && cap->chunks.size() <= 1) {
    fail(path + ": raw bytes, not a graspd capture: fuse needs the host times a capture carries");
  }
  if (auto dev = cap->header.get("device"); dev && *dev != device) {
    fail(path + ": header key device: '" + *dev + "', expected " + device);
  }
  return std::move(cap.value());
}

cg::RecordFormat glove_format(const tp::Capture& cap, const std::string& path) {
  cg::RecordFormat f;
  if (auto n = cap.header.get_int("sensors")) f.sensors = static_cast<int>(*n);
  f.timestamp = cap.header.get_int("timestamp").value_or(0) != 0;
  f.status = cap.header.get_int("status").value_or(0) != 0;
  f.hires = cap.header.get_int("hires").value_or(0) != 0;
  if (f.hires) f.sensors = static_cast<int>(cg::kHiresSensors);
  if (f.sensors < 1 || f.sensors > static_cast<int>(core::kMaxGloveSensors)) {
    fail(path + ": header key sensors: " + std::to_string(f.sensors) + " is not 1..22");
  }
  return f;
}

void glove_samples(const std::string& path, std::vector<Timed>& out, fusion::CaptureStart& start_out) {
  const tp::Capture cap = load_capture(path, "cyberglove");
  start_out.host_start_ns = host_start(cap);
  start_out.start_realtime_ns = cap.header.get_int("start_realtime_ns");
  const cg::RecordFormat format = glove_format(cap, path);
  cg::Decoder dec(format);
  dec.expect_records();
  cg::RecordClock clock(format.hires, static_cast<int>(cap.header.get_int("multiplier").value_or(3)));
  const Nanos start = host_start(cap);
  for (const tp::CaptureChunk& chunk : cap.chunks) {
    if (chunk.dir != tp::Direction::from_device) continue;
    std::span<const std::uint8_t> in(chunk.bytes);
    while (!in.empty()) {
      cg::Event ev;
      const std::size_t used = dec.next(in, ev);
      in = in.subspan(used);
      if (ev.kind != cg::EventKind::record) {
        if (used == 0) break;
        continue;
      }
      Timed t;
      t.glove = true;
      t.host_ns = start + chunk.t_ns;
      t.g = clock.sample(ev.record, t.host_ns);
      out.push_back(t);
    }
  }
  dec.finish();
}

gy::CanConfig can_config(const FuseArgs& args, const core::Subject& subject) {
  gy::CanConfig cfg;
  cfg.channels = args.can_channels.value_or(static_cast<int>(subject.exo.channels()));
  try {
    cfg.base_id = static_cast<std::uint32_t>(std::stoul(args.can_base_id, nullptr, 0));
  } catch (const std::exception&) {
    fail("--can-base-id: '" + args.can_base_id + "' is not a number");
  }
  return cfg;
}

// The glove capture's start and first record: what a candump log is lined up with (fusion/timeline.hpp).
struct GloveTimeline {
  fusion::CaptureStart start;
  Nanos first_host_ns = 0;
};

void exo_from_candump(const std::string& path, const FuseArgs& args, const core::Subject& subject,
                      const GloveTimeline& glove, std::vector<Timed>& out) {
  auto log = tp::load_candump(path);
  if (!log) fail(log.error().message);
  gy::CanReassembler can(can_config(args, subject));
  gy::FrameClock frames(args.exo_rate_hz);
  if (log->empty()) return;
  const fusion::CandumpAlignment align = fusion::align_candump(glove.start, glove.first_host_ns, log->front().time_ns);
  if (align.guessed) std::cerr << "graspctl fuse: warning: " << path << ": " << align.how << "\n";
  for (const tp::CandumpEntry& e : log.value()) {
    gy::CanRecord rec{e.frame.id, e.frame.extended, e.frame.dlc, e.frame.data};
    gy::Frame f;
    if (can.feed(rec, f).frame) {
      Timed t;
      t.host_ns = e.time_ns + align.shift_ns;
      t.e = frames.sample(f, t.host_ns);
      out.push_back(t);
    }
  }
  can.finish();
}

void exo_samples(const std::string& path, const FuseArgs& args, const core::Subject& subject,
                 const GloveTimeline& glove, std::vector<Timed>& out) {
  auto head = tp::load_capture_or_raw(path);
  if (head && head->header.keys.empty() && head->chunks.size() == 1) {
    const std::vector<std::uint8_t>& b = head->chunks.front().bytes;
    if (tp::parse_candump(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()))) {
      return exo_from_candump(path, args, subject, glove, out);
    }
  }
  const tp::Capture cap = load_capture(path, "gypsy");
  gy::SerialDecoder dec;
  gy::FrameClock frames(args.exo_rate_hz);
  const Nanos start = host_start(cap);
  for (const tp::CaptureChunk& chunk : cap.chunks) {
    if (chunk.dir != tp::Direction::from_device) continue;
    dec.feed(chunk.bytes, [&](const gy::Frame& f, std::uint32_t) {
      Timed t;
      t.host_ns = start + chunk.t_ns;
      t.e = frames.sample(f, t.host_ns);
      out.push_back(t);
    });
  }
  dec.finish();
}

void append_vec(std::string& s, const core::Vec3& v) { fmt::format_to(std::back_inserter(s), "[{},{},{}]", v.x, v.y, v.z); }

template <std::size_t N>
void append_points(std::string& s, const std::array<core::Vec3, N>& pts) {
  s += '[';
  for (std::size_t i = 0; i < N; ++i) {
    if (i) s += ',';
    append_vec(s, pts[i]);
  }
  s += ']';
}

// One fused frame as a JSON line; the arm and keypoints are null in a stale frame (nothing is invented).
std::string frame_json(const fusion::FusedFrame& f) {
  std::string s = fmt::format("{{\"t_ns\":{}", f.t_ns);
  const std::pair<const char*, const core::Vec3*> joints[] = {{"shoulder", &f.shoulder}, {"elbow", &f.elbow},
                                                               {"wrist", &f.wrist}};
  for (const auto& [name, v] : joints) {
    fmt::format_to(std::back_inserter(s), ",\"{}\":", name);
    if (f.stale) {
      s += "null";
    } else {
      append_vec(s, *v);
    }
  }
  s += ",\"fingertips\":";
  f.stale ? void(s += "null") : append_points(s, f.fingertips);
  s += ",\"palm\":";
  f.stale ? void(s += "null") : append_points(s, f.palm);
  s += ",\"hand_rad\":[";
  for (std::size_t i = 0; i < f.hand_rad.size(); ++i) fmt::format_to(std::back_inserter(s), "{}{}", i ? "," : "", f.hand_rad[i]);
  fmt::format_to(std::back_inserter(s), "],\"cf\":{},\"stale\":{},\"extrapolated\":{}}}\n", f.cf, f.stale,
                 f.extrapolated);
  return s;
}

void print_totals(const fusion::Fuser& fuser) {
  const fusion::FuserStats& st = fuser.stats();
  std::cerr << fmt::format(
      "{{\"frames\":{},\"stale\":{},\"extrapolated\":{},\"glove_samples\":{},\"exo_samples\":{},"
      "\"rejected_glove\":{},\"rejected_exo\":{},\"glove_clock_resets\":{},\"exo_clock_resets\":{}}}\n",
      st.frames, st.stale_frames, st.extrapolated_frames, st.glove_samples, st.exo_samples, st.rejected_glove,
      st.rejected_exo, fuser.glove_clock().stats().resets, fuser.exo_clock().stats().resets);
}

fusion::TimeRange range_of(std::span<const Timed> samples) {
  fusion::TimeRange r{samples.front().host_ns, samples.front().host_ns};
  for (const Timed& t : samples) {
    r.first_ns = std::min(r.first_ns, t.host_ns);
    r.last_ns = std::max(r.last_ns, t.host_ns);
  }
  return r;
}

// samples holds the glove's records, then the exoskeleton's frames. When no exo frame comes within the
// extrapolation bound of the glove's times every frame will be stale: say so, with both logs' time ranges.
bool warn_if_apart(const FuseArgs& args, std::span<const Timed> samples, std::size_t gloves, Nanos slack_ns) {
  const fusion::TimeRange glove = range_of(samples.first(gloves));
  const fusion::TimeRange exo = range_of(samples.subspan(gloves));
  if (fusion::reaches(glove, exo, slack_ns)) return false;
  std::cerr << "graspctl fuse: warning: no exoskeleton frame overlaps the glove's times: " << args.glove << " "
            << fusion::range_text(glove) << ", " << args.exo << " " << fusion::range_text(exo)
            << " (host clock; is one log stamped from 0 s, or from another run?)\n";
  return true;
}

int run_fuse(const FuseArgs& args) {
  auto subject = core::load_subject(args.subject);
  if (!subject) fail("--subject: " + subject.error().message);
  fusion::FuserOptions options;
  options.max_delay_ns = static_cast<Nanos>(args.max_delay_ms * 1e6);
  options.exo_history.max_extrapolation_ns = static_cast<Nanos>(args.max_extrapolation_ms * 1e6);
  options.wrist = args.wrist == "exo" ? fusion::WristSource::exo : fusion::WristSource::glove;
  auto fuser = fusion::Fuser::create(*subject, options);
  if (!fuser) fail("--subject: " + fuser.error().message);
  LiveFuseArgs live_args = args.live;
  const ExoInput& exo_in = live_args.exo;
  const int exo_inputs = !exo_in.serial_port.empty() + !exo_in.can_interface.empty() + !exo_in.can_replay.empty();
  const bool live = !live_args.glove_port.empty() || exo_inputs > 0;
  if (live) {
    if (live_args.glove_port.empty() || exo_inputs != 1 || !args.glove.empty() || !args.exo.empty()) {
      fail("live fusion needs --glove-port and one of --exo-port, --exo-can, --exo-can-replay (and no --glove / "
           "--exo files)");
    }
    live_args.exo.rate_hz = args.exo_rate_hz;
    live_args.exo.can = can_config(args, *subject);
    if (auto st = check_exo_input(live_args.exo); !st) fail(st.error().message);
    const int rc = run_fuse_live(*fuser, live_args, [](const fusion::FusedFrame& f) {
      const std::string line = frame_json(f);
      std::fwrite(line.data(), 1, line.size(), stdout);
    });
    print_totals(*fuser);
    return rc;
  }
  if (args.glove.empty() || args.exo.empty()) fail("give --glove and --exo capture files (or both live ports)");

  std::vector<Timed> samples;
  GloveTimeline glove;
  glove_samples(args.glove, samples, glove.start);
  const std::size_t gloves = samples.size();
  if (gloves == 0) fail(args.glove + ": no glove records decoded");
  glove.first_host_ns = samples.front().host_ns;
  exo_samples(args.exo, args, *subject, glove, samples);
  if (samples.size() == gloves) fail(args.exo + ": no exoskeleton frames decoded");
  if (const std::size_t n = samples.front().g.sensors; n != subject->glove.sensors) {
    fail(args.glove + ": records carry " + std::to_string(n) + " sensors but " + args.subject + " has glove.sensors = " +
         std::to_string(subject->glove.sensors));
  }
  if (const std::size_t n = samples[gloves].e.channels; n < subject->exo.channels()) {
    fail(args.exo + ": frames carry " + std::to_string(n) + " channels but " + args.subject + "'s exo.offset has " +
         std::to_string(subject->exo.channels()));
  }
  const bool apart = warn_if_apart(args, samples, gloves, options.exo_history.max_extrapolation_ns);
  std::stable_sort(samples.begin(), samples.end(), [](const Timed& a, const Timed& b) { return a.host_ns < b.host_ns; });

  std::vector<fusion::FusedFrame> frames;
  std::string out;
  auto print = [&] {
    for (const fusion::FusedFrame& f : frames) out += frame_json(f);
    frames.clear();
    if (out.size() > (1u << 16)) {
      std::fwrite(out.data(), 1, out.size(), stdout);
      out.clear();
    }
  };
  for (const Timed& t : samples) {
    t.glove ? fuser->add_glove(t.g) : fuser->add_exo(t.e);
    fuser->poll(t.host_ns, frames);
    print();
  }
  fuser->flush(frames);
  print();
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
  const bool all_stale = apart && fuser->stats().stale_frames == fuser->stats().frames;
  if (all_stale) {
    std::cerr << "graspctl fuse: every frame is stale: " << args.glove << " and " << args.exo
              << " do not overlap in time\n";
  }
  print_totals(*fuser);  // the totals stay the last stderr line
  return all_stale ? 1 : 0;
}


}  // namespace

void add_fusion_commands(CLI::App& app) {
  auto args = std::make_shared<FuseArgs>();
  auto* cmd = app.add_subcommand(
      "fuse", "Fuse a CyberGlove capture and a Gypsy capture (or candump log) with a subject's calibration: one "
              "JSON object per glove record on stdout, totals on stderr");
  cmd->add_option("--subject", args->subject, "Subject file (TOML: segment lengths, exo and glove calibration)")
      ->required();
  cmd->add_option("--glove", args->glove, "CyberGlove capture file ('# device: cyberglove', its options in the header)");
  cmd->add_option("--exo", args->exo, "Gypsy capture file ('# device: gypsy') or candump log of the CAN frame set");
  cmd->add_option("--glove-port", args->live.glove_port,
                  "Live: the CyberGlove's serial port (with --exo-port, --exo-can or --exo-can-replay)");
  cmd->add_option("--exo-port", args->live.exo.serial_port, "Live: the Gypsy's serial port (with --glove-port)");
  cmd->add_option("--exo-can", args->live.exo.can_interface,
                  "Live: the Gypsy's CAN frame set on this SocketCAN interface (with --glove-port; --can-base-id, "
                  "--can-channels)");
  cmd->add_option("--exo-can-replay", args->live.exo.can_replay,
                  "Live: a candump log played at its own pace through the same CAN path as --exo-can (for machines "
                  "without SocketCAN, and tests)");
  cmd->add_option("--seconds", args->live.seconds, "Live: stop after this many seconds (0 = until Ctrl-C)")
      ->capture_default_str();
  cmd->add_option("--max-delay-ms", args->max_delay_ms,
                  "Host time a glove record may wait for the exoskeleton to reach its time (0 = fuse at once)")
      ->capture_default_str();
  cmd->add_option("--max-extrapolation-ms", args->max_extrapolation_ms,
                  "Farthest the arm is extrapolated past its samples; beyond, frames are stale")
      ->capture_default_str();
  cmd->add_option("--wrist", args->wrist, "What tilts the hand: the glove's wrist sensors or the exoskeleton's")
      ->check(CLI::IsMember({"glove", "exo"}))
      ->capture_default_str();
  cmd->add_option("--exo-rate", args->exo_rate_hz, "Nominal exoskeleton frame rate: device time = counter / rate")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--can-channels", args->can_channels, "CAN input: channels per frame (default: the subject's)")
      ->check(CLI::Range(1, gy::kMaxChannels));
  cmd->add_option("--can-base-id", args->can_base_id, "CAN input: CAN id of the sync frame")->capture_default_str();
  cmd->footer(
      "Each line: {\"t_ns\",\"shoulder\",\"elbow\",\"wrist\",\"fingertips\"(5),\"palm\"(3),\"hand_rad\"(22),\"cf\","
      "\"stale\",\"extrapolated\"}; lab frame, Z up, metres; t_ns is the glove record's time on the host clock "
      "(capture '# host_start_ns:' + capture time, device ticks dejittered). A candump log in wall-clock (epoch) "
      "time is moved onto that clock through the glove capture's '# start_realtime_ns:' (written by `graspctl "
      "capture`); without it its first frame is put at the first glove record, with a warning. A stale frame (no arm within "
      "--max-extrapolation-ms) has null arm and keypoints. Raw byte files are refused: fusion needs host times. "
      "When no exoskeleton frame comes within --max-extrapolation-ms of the glove's times a warning on stderr "
      "gives both files' time ranges, and if every frame is then stale fuse exits 1.");
  cmd->callback([args] {
    if (const int rc = run_fuse(*args); rc != 0) throw CLI::RuntimeError(rc);
  });
  add_calibrate_command(app);
}

}  // namespace graspd::tools
