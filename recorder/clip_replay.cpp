// Offline clip replay: walk, decode per device, re-fuse, compare (see clip_replay.hpp).
//
// Why the default tolerance is what it is (ReplayTolerance): the glove's joint angles and cf are pure functions of
// the raw bytes and the calibration, so they must agree to rounding (1e-9). Frame times and arm positions are not:
// the recorder fused a whole session in one Fuser, so its device→host clock fits were warm when the clip began,
// and the clip does not store their state. A replay warms its fits from the take's own arrivals
// (clip_replay_clock.hpp), which gives the warm line to within the jitter's average over the take. Measured on the
// 120 clips of `graspctl sim dataset --subjects 3 --seed 5` (J = ±2 ms; 2026-12-23): the largest t_ns difference
// per clip is 0.01-0.45 ms, median 0.13 ms, against 0.58-2.04 ms, median 1.16 ms, with --cold-clocks (always in
// the first frames). 4 ms = 2 J leaves room for a host whose load changed as the take began; what lies beyond is
// reported as frames that differ in t_ns alone. (The pairing does not depend on it: frames pair in order, and a
// first frame that a loaded host's jitter puts further off is paired all the same and reported as t_ns.)
// Positions: both clocks are started alike, so their errors largely cancel; the largest on the same 120 clips is
// 0.29 mm (fingertips; hand_rad and cf 0), and 5 mm is a bound well under what a wrong byte, a dropped record or
// another calibration produces (centimetres on the fingertips, and hand_rad / cf off at once).
#include "recorder/clip_replay.hpp"

#include <algorithm>

#include "recorder/clip_replay_fuse.hpp"

namespace graspd::recorder {
namespace {

core::Result<core::Subject> subject_from_calibration(const v1::ClipHeader& header) {
  const v1::ClipCalibration& c = header.calibration();
  if (c.shoulder_m_size() != 3) return core::make_error("header calibration.shoulder_m: needs 3 values");
  if (c.exo_channel_map_size() != static_cast<int>(core::kArmAxes)) {
    return core::make_error("header calibration.exo_channel_map: needs " + std::to_string(core::kArmAxes) + " values");
  }
  core::Subject s;
  s.id = header.subject_id();
  s.hand = c.hand() == "left" ? core::Hand::left : core::Hand::right;
  s.arm.shoulder_m = {c.shoulder_m(0), c.shoulder_m(1), c.shoulder_m(2)};
  s.arm.upper_arm_m = c.upper_arm_m();
  s.arm.forearm_m = c.forearm_m();
  s.arm.hand_m = c.hand_m();
  for (std::size_t i = 0; i < core::kArmAxes; ++i) {
    const int ch = c.exo_channel_map(static_cast<int>(i));
    if (ch < 0) return core::make_error("header calibration.exo_channel_map[" + std::to_string(i) + "]: negative");
    s.exo.channel[i] = static_cast<std::size_t>(ch);
  }
  s.exo.offset.assign(c.exo_offset().begin(), c.exo_offset().end());
  s.exo.gain_deg.assign(c.exo_gain_deg().begin(), c.exo_gain_deg().end());
  s.glove.sensors = static_cast<std::size_t>(std::max(0, c.glove_sensors()));
  s.glove.offset.assign(c.glove_offset().begin(), c.glove_offset().end());
  s.glove.gain_rad.assign(c.glove_gain_rad().begin(), c.glove_gain_rad().end());
  s.glove.flat_raw.assign(c.glove_flat_raw().begin(), c.glove_flat_raw().end());
  s.glove.fist_raw.assign(c.glove_fist_raw().begin(), c.glove_fist_raw().end());
  if (auto st = core::validate_subject(s); !st) return core::make_error("header calibration: " + st.error().message);
  return s;
}

void note_devices(ClipReplay& out) {
  for (const DeviceReplay* d : {&out.glove, &out.exo}) {
    if (d->chunks_from == 0) {
      out.notes.push_back("no raw chunks for " + d->name + (d->in_header ? " (the header lists it)" : "") +
                          ": nothing of it to replay");
    } else if (d->records == 0) {
      out.notes.push_back(d->name + ": " + std::to_string(d->bytes_from) + " bytes but no good record (format " +
                          d->format + ")");
    }
  }
  for (const SkippedChunk& s : out.contents.skipped) {
    out.notes.push_back("bad chunk at offset " + std::to_string(s.bad.offset) + " (" + s.bad.reason +
                        "), carried on at offset " + std::to_string(s.resumed_at));
  }
}

}  // namespace

core::Result<core::Subject> subject_from_header(const v1::ClipHeader& header) {
  if (header.calibration().shoulder_m_size() == 0 && !header.subject_toml().empty()) {
    return core::parse_subject(header.subject_toml(), "header subject_toml");
  }
  return subject_from_calibration(header);
}

core::Nanos recorded_fuse_delay_ns(const v1::ClipHeader& header) {
  if (header.has_fuse_delay_ns()) return header.fuse_delay_ns();
  const bool graspd = std::any_of(header.devices().begin(), header.devices().end(), [](const v1::ClipDeviceInfo& d) {
    return d.options().contains("config_name");
  });
  return graspd ? 0 : kRecordedFuseDelayNs;
}

core::Result<ClipReplay> replay_clip(std::span<const std::uint8_t> file, const ReplayOptions& options) {
  ClipReplay out;
  out.contents = walk_clip(file);
  if (!out.contents.not_a_clip.empty()) return core::make_error("not a clip: " + out.contents.not_a_clip);
  if (!out.contents.header) return core::make_error("no readable header chunk: nothing says how to decode the bytes");
  auto subject = subject_from_header(*out.contents.header);
  if (!subject) return subject.error();
  DecodedDevices decoded = decode_devices(out.contents);
  out.glove = decoded.glove;
  out.exo = decoded.exo;
  note_devices(out);
  if (!decoded.glove_samples.empty() && !decoded.exo_samples.empty()) {
    fusion::FuserOptions fo;
    const v1::ClipHeader& h = *out.contents.header;
    out.max_delay_ns = options.max_delay_ns.value_or(recorded_fuse_delay_ns(h));
    out.max_delay_from = options.max_delay_ns     ? "asked"
                         : h.has_fuse_delay_ns()  ? "clip header"
                         : out.max_delay_ns == 0 ? "graspd's clips without it"
                                                 : "graspctl's clips without it";
    fo.max_delay_ns = out.max_delay_ns;
    fo.exo_history.max_extrapolation_ns = options.max_extrapolation_ns;
    auto fused = fuse_take(out.contents, decoded, *subject, fo, options.warm_clocks);
    if (!fused) return fused.error();
    out.frames = std::move(fused->frames);
    out.fuser_stats = fused->stats;
    out.clocks = fused->clocks;
    out.re_fused = true;
  } else {
    out.notes.push_back("fusion needs samples from both devices: the stored frames are not compared");
  }
  out.comparison = compare_frames(out.contents.frames, out.frames, options.tolerance);
  if (!out.re_fused) out.comparison.match = false;
  return out;
}

}  // namespace graspd::recorder
