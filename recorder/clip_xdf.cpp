// Clips → XDF streams (docs/xdf-export.md).
#include "recorder/clip_xdf.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <numeric>

#include <fmt/format.h>

#include "core/kinematics.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/clip_replay.hpp"
#include "recorder/clip_replay_devices.hpp"
#include "recorder/clip_replay_walk.hpp"

namespace graspd::recorder {
namespace {

// 22-sensor wire order (core::HandSensor, docs/device-cyberglove.md "Sensor order").
constexpr std::array<const char*, 22> kGloveSensorNames = {
    "thumb_rotation", "thumb_mcp",  "thumb_ip",   "thumb_abduction",        "index_mcp",  "index_pip",
    "index_dip",      "middle_mcp", "middle_pip", "middle_dip",             "middle_index_abduction",
    "ring_mcp",       "ring_pip",   "ring_dip",   "ring_middle_abduction",  "pinkie_mcp", "pinkie_pip",
    "pinkie_dip",     "pinkie_ring_abduction",    "palm_arch",              "wrist_pitch", "wrist_yaw"};

// Sensor labels for a glove of `sensors` sensors: the 22 names; an 18-sensor glove has no DIP sensors.
std::vector<std::string> glove_labels(std::size_t sensors) {
  std::vector<std::string> names;
  if (sensors == 22 || sensors == 18) {
    for (const char* n : kGloveSensorNames) {
      if (sensors == 18 && std::string_view(n).ends_with("_dip")) continue;
      names.emplace_back(n);
    }
  } else {
    for (std::size_t i = 0; i < sensors; ++i) names.push_back(fmt::format("sensor{}", i));
  }
  return names;
}

xdf::Stream numeric(std::uint32_t id, std::string name, std::string type, std::string source) {
  xdf::Stream s;
  s.id = id;
  s.name = std::move(name);
  s.type = std::move(type);
  s.source_id = std::move(source);
  return s;
}

double seconds(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

const v1::ClipDeviceInfo* device_info(const v1::ClipHeader& h, v1::ClipDevice device) {
  for (const auto& d : h.devices()) {
    if (d.device() == device) return &d;
  }
  return nullptr;
}

double rate_option(const v1::ClipHeader& h, v1::ClipDevice device, double fallback) {
  const v1::ClipDeviceInfo* info = device_info(h, device);
  if (!info) return fallback;
  const auto it = info->options().find("rate_hz");
  if (it == info->options().end()) return fallback;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used == it->second.size() && v > 0) return v;
  } catch (const std::exception&) {
  }
  return fallback;
}

// Puts a stream's samples in time order (stable: equal times keep their order). Device samples arrive in order
// and clips are taken in order, so this normally moves nothing.
void sort_by_time(xdf::Stream& s) {
  if (std::is_sorted(s.times_s.begin(), s.times_s.end())) return;
  std::vector<std::size_t> order(s.samples());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.times_s[a] < s.times_s[b]; });
  const std::size_t n = s.channels.size();
  xdf::Stream sorted = s;
  for (std::size_t i = 0; i < order.size(); ++i) {
    sorted.times_s[i] = s.times_s[order[i]];
    for (std::size_t k = 0; k < n; ++k) {
      if (s.format == xdf::Format::string) {
        sorted.strings[i * n + k] = s.strings[order[i] * n + k];
      } else {
        sorted.values[i * n + k] = s.values[order[i] * n + k];
      }
    }
  }
  s = std::move(sorted);
}

struct Builder {
  xdf::Stream fused = numeric(kXdfFused, "graspd fused frames", "MoCap", "graspd-fusion");
  xdf::Stream glove = numeric(kXdfGloveAngles, "graspd glove angles", "MoCap", "graspd-cyberglove");
  xdf::Stream glove_raw = numeric(kXdfGloveRaw, "graspd glove raw", "Raw", "graspd-cyberglove");
  xdf::Stream exo = numeric(kXdfExoAngles, "graspd exoskeleton angles", "MoCap", "graspd-gypsy");
  xdf::Stream exo_raw = numeric(kXdfExoRaw, "graspd exoskeleton raw", "Raw", "graspd-gypsy");
  xdf::Stream markers = numeric(kXdfMarkers, "graspd markers", "Markers", "graspd-recorder");
  std::optional<std::size_t> sensors, raw_sensors, channels;
  bool first = true;

  Builder() {
    for (const char* joint : {"shoulder", "elbow", "wrist"}) {
      for (const char* axis : {"x", "y", "z"}) fused.channels.push_back({fmt::format("{}_{}", joint, axis), "meters", "Position"});
    }
    for (int f = 0; f < 5; ++f) {
      for (const char* axis : {"x", "y", "z"}) fused.channels.push_back({fmt::format("fingertip{}_{}", f, axis), "meters", "Position"});
    }
    for (int p = 0; p < 3; ++p) {
      for (const char* axis : {"x", "y", "z"}) fused.channels.push_back({fmt::format("palm{}_{}", p, axis), "meters", "Position"});
    }
    fused.channels.push_back({"cf", "", "ConvergenceFactor"});
    fused.channels.push_back({"stale", "", "Flag"});
    for (std::string_view axis : core::kArmAxisKeys) exo.channels.push_back({std::string(axis), "radians", "JointAngle"});
    glove_raw.format = exo_raw.format = xdf::Format::int16;
    markers.format = xdf::Format::string;
    markers.channels.push_back({"event", "", "Marker"});
  }

  // Checks that a clip's count agrees with the clips before it; the first clip sets it.
  core::Status agree(std::optional<std::size_t>& have, std::size_t count, const std::string& clip, const char* field) {
    if (!have) {
      have = count;
      return core::ok_status();
    }
    if (*have == count) return core::ok_status();
    return core::make_error(fmt::format("{}: {}: {}, the clips before it have {}", clip, field, count, *have));
  }
};

void put_points(std::vector<double>& out, const google::protobuf::RepeatedField<double>& v, int n) {
  for (int i = 0; i < n; ++i) out.push_back(i < v.size() ? v[i] : 0.0);
}

}  // namespace

std::string xdf_marker_text(const std::string& trial_id, int kind, const std::string& text) {
  std::string out = fmt::format("{} {}", event_kind_name(static_cast<v1::TrialEventKind>(kind)), trial_id);
  if (!text.empty()) out += ": " + text;
  return out;
}

core::Result<ClipXdf> clips_to_xdf(const std::vector<NamedClip>& clips) {
  Builder b;
  ClipXdf result;
  for (const NamedClip& named : clips) {
    ClipContents contents;
    ScanVisitors visit;
    visit.on_frame = [&](const v1::ClipFrame& f, std::uint64_t) { contents.frames.push_back(f); };
    visit.on_raw = [&](const v1::RawChunk& r, std::uint64_t offset) { contents.raw.push_back({r, offset}); };
    const ClipScan scan = scan_clip(named.bytes, visit);
    if (!scan.header) {
      return core::make_error(fmt::format("{}: not a readable clip: {}", named.name, damage_text(scan)));
    }
    result.damaged = result.damaged || !scan.skipped.empty();
    for (const SkippedRange& r : scan.skipped) {
      result.warnings.push_back(fmt::format("{}: offset {}: {} ({} bytes skipped)", named.name, r.offset, r.reason, r.length));
    }
    contents.header = scan.header;
    contents.events = scan.events;
    const v1::ClipHeader& h = *scan.header;

    // Fused frames and the glove angles they carry, at the frames' times.
    const std::size_t sensors = contents.frames.empty() ? 0 : static_cast<std::size_t>(contents.frames.front().hand_rad_size());
    if (!contents.frames.empty()) {
      if (auto st = b.agree(b.sensors, sensors, named.name, "frame hand_rad count"); !st) return st.error();
    }
    for (const v1::ClipFrame& f : contents.frames) {
      b.fused.times_s.push_back(seconds(f.t_ns()));
      put_points(b.fused.values, f.shoulder(), 3);
      put_points(b.fused.values, f.elbow(), 3);
      put_points(b.fused.values, f.wrist(), 3);
      put_points(b.fused.values, f.fingertips(), 15);
      put_points(b.fused.values, f.palm(), 9);
      b.fused.values.push_back(f.cf());
      b.fused.values.push_back(f.stale() ? 1.0 : 0.0);
      b.glove.times_s.push_back(seconds(f.t_ns()));
      put_points(b.glove.values, f.hand_rad(), static_cast<int>(sensors));
    }

    // The devices' own samples, decoded from the clip's raw bytes, at their host arrival times.
    const DecodedDevices decoded = decode_devices(contents);
    for (const core::GloveSample& g : decoded.glove_samples) {
      if (auto st = b.agree(b.raw_sensors, g.sensors, named.name, "glove record sensor count"); !st) return st.error();
      b.glove_raw.times_s.push_back(seconds(g.host_ns));
      for (std::uint16_t v : g.values()) b.glove_raw.values.push_back(v);
    }
    const auto subject = subject_from_header(h);
    for (const core::ExoSample& e : decoded.exo_samples) {
      if (auto st = b.agree(b.channels, e.channels, named.name, "exoskeleton frame channel count"); !st) return st.error();
      b.exo_raw.times_s.push_back(seconds(e.host_ns));
      for (std::uint16_t v : e.values()) b.exo_raw.values.push_back(v);
      if (subject && subject->exo.channels() <= e.channels) {
        const core::ArmAngles a = core::arm_angles(subject->exo, e.values());
        b.exo.times_s.push_back(seconds(e.host_ns));
        b.exo.values.insert(b.exo.values.end(), a.rad.begin(), a.rad.end());
      }
    }
    if (!decoded.exo_samples.empty() && !subject) {
      result.warnings.push_back(fmt::format("{}: no exoskeleton angles: {}", named.name, subject.error().message));
    } else if (!decoded.exo_samples.empty() && subject->exo.channels() > decoded.exo_samples.front().channels) {
      result.warnings.push_back(fmt::format("{}: no exoskeleton angles: the calibration has {} channels, the frames {}",
                                          named.name, subject->exo.channels(), decoded.exo_samples.front().channels));
    }

    for (const v1::TrialEvent& e : contents.events) {
      b.markers.times_s.push_back(seconds(e.host_ns()));
      b.markers.strings.push_back(xdf_marker_text(h.trial_id(), e.kind(), e.text()));
    }
    if (b.first) {
      b.first = false;
      b.fused.nominal_srate = b.glove.nominal_srate = b.glove_raw.nominal_srate =
          rate_option(h, v1::CLIP_DEVICE_CYBERGLOVE, 0.0);
      b.exo.nominal_srate = b.exo_raw.nominal_srate = rate_option(h, v1::CLIP_DEVICE_GYPSY, 120.0);
    }
  }
  for (const std::string& label : glove_labels(b.sensors.value_or(0))) b.glove.channels.push_back({label, "radians", "JointAngle"});
  const std::vector<std::string> raw_labels = glove_labels(b.raw_sensors.value_or(b.sensors.value_or(0)));
  for (const std::string& label : raw_labels) b.glove_raw.channels.push_back({label, "counts", "Raw"});
  for (std::size_t c = 0; c < b.channels.value_or(core::kArmAxes); ++c) {
    b.exo_raw.channels.push_back({fmt::format("channel{}", c), "counts", "Raw"});
  }
  for (xdf::Stream* s : {&b.fused, &b.glove, &b.glove_raw, &b.exo, &b.exo_raw, &b.markers}) {
    sort_by_time(*s);
    // A stream needs a channel: a glove stream with no frames at all gets one placeholder label.
    if (s->channels.empty()) s->channels.push_back({"none", "", ""});
    result.file.streams.push_back(std::move(*s));
  }
  return result;
}

}  // namespace graspd::recorder
