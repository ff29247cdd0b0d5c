// Qualisys import: map → marker indices, gap filling, per-frame arm / hand / object, then the shared assembly.
#include "importers/qualisys_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "importers/map_reader.hpp"
#include "importers/marker_hand.hpp"

namespace graspd::importers {
namespace {

std::string file_stem(const std::string& path) {
  std::size_t slash = path.rfind('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::size_t dot = base.rfind('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

double positive_fraction(const MapReader& r, const char* key, double fallback) {
  const double v = r.opt_number(key).value_or(fallback);
  if (!(v > 0.0 && v < 1.0)) r.fail(key, "expected a number between 0 and 1");
  return v;
}

}  // namespace

core::Result<MarkerMap> read_marker_map(const std::string& path) {
  try {
    MapReader r(path);
    MarkerMap m;
    m.take = r.opt_string("take.name").value_or("");
    m.subject = r.string("take.subject");
    if (auto g = r.opt_integer("take.max_gap_frames")) {
      if (*g < 0) r.fail("take.max_gap_frames", "expected an integer >= 0");
      m.max_gap_frames = static_cast<std::size_t>(*g);
    }
    m.shoulder = r.string("arm.shoulder");
    m.elbow = r.string("arm.elbow");
    m.back = r.strings("hand.back", 3);
    m.wrist = r.opt_strings("arm.wrist").value_or(m.back);
    m.tips = r.strings("hand.tips", kMarkerFingers);
    m.middles = r.strings("hand.middles", kMarkerFingers);
    const auto flat = r.opt_number("hand.flat_spread_m");
    const auto fist = r.opt_number("hand.fist_spread_m");
    if (flat.has_value() != fist.has_value()) {
      r.fail(flat ? "hand.fist_spread_m" : "hand.flat_spread_m", "missing (give both spreads or neither)");
    }
    if (flat) {
      if (!(*flat > *fist && *fist >= 0.0)) r.fail("hand.fist_spread_m", "must be >= 0 and smaller than hand.flat_spread_m");
      m.spread = SpreadCalibration{*flat, *fist, false};
    }
    m.object_name = r.string("object.name");
    m.object_markers = r.strings("object.markers");
    const std::string layout = r.opt_string("object.layout").value_or("centroid");
    if (layout == "rectangle_corners") {
      m.layout = ObjectLayout::rectangle_corners;
      if (m.object_markers.size() != 3) r.fail("object.markers", "rectangle_corners takes exactly 3 markers");
    } else if (layout != "centroid") {
      r.fail("object.layout", "expected \"centroid\" or \"rectangle_corners\"");
    }
    m.object_size_m = r.opt_vec3("object.size_m");
    if (m.object_size_m && (m.object_size_m->x < 0 || m.object_size_m->y < 0 || m.object_size_m->z < 0)) {
      r.fail("object.size_m", "sizes must be >= 0");
    }
    m.thickness_m = r.opt_number("object.thickness_m").value_or(0.0);
    if (m.thickness_m < 0) r.fail("object.thickness_m", "must be >= 0");
    m.margin_m = r.opt_number("object.margin_m").value_or(0.0);
    if (auto why = matcher::margin_problem(m.margin_m)) r.fail("object.margin_m", std::string(*why));
    if (auto v = r.opt_number("segment.rest_speed_m_s")) {
      if (!(*v > 0)) r.fail("segment.rest_speed_m_s", "must be > 0");
      m.segment.rest_speed_m_s = *v;
    }
    m.segment.enter_fraction = positive_fraction(r, "segment.enter_fraction", m.segment.enter_fraction);
    m.segment.leave_fraction = positive_fraction(r, "segment.leave_fraction", m.segment.leave_fraction);
    if (!(m.segment.leave_fraction > m.segment.enter_fraction)) {
      r.fail("segment.leave_fraction", "must be larger than segment.enter_fraction");
    }
    return m;
  } catch (const MapError& e) {
    return core::make_error(e.message);
  }
}

matcher::ObjectBox object_box_from_markers(const std::vector<core::Vec3>& p, const MarkerMap& map) {
  matcher::ObjectBox b;
  std::vector<core::Vec3> corners = p;
  if (map.layout == ObjectLayout::rectangle_corners && p.size() == 3) {
    // The two farthest apart are opposite corners; the fourth corner mirrors the third through the middle.
    std::size_t a = 0, c = 1;
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t j = i + 1; j < 3; ++j) {
        if (core::distance(p[i], p[j]) > core::distance(p[a], p[c])) a = i, c = j;
      }
    }
    const std::size_t k = 3 - a - c;
    b.center_m = (p[a] + p[c]) * 0.5;
    corners.push_back(p[a] + p[c] - p[k]);
  } else {
    for (const core::Vec3& q : p) b.center_m += q;
    b.center_m *= 1.0 / static_cast<double>(p.size());
  }
  if (map.object_size_m) {
    b.size_m = *map.object_size_m;
  } else {
    core::Vec3 lo = corners[0], hi = corners[0];
    for (const core::Vec3& q : corners) {
      lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
      hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
    }
    const core::Vec3 e = hi - lo;
    b.size_m = {std::max(e.x, map.thickness_m), std::max(e.y, map.thickness_m), std::max(e.z, map.thickness_m)};
  }
  b.margin_m = map.margin_m;
  return b;
}

core::Result<ImportResult> import_qualisys(MarkerTake take, const MarkerMap& map) {
  // Every mapped name must be a marker of the take; each used marker's gaps are filled once.
  std::vector<std::size_t> used;
  const auto index = [&](const std::string& name, const char* key, std::size_t& out) -> core::Status {
    auto i = take.index_of(name);
    if (!i) return core::make_error(take.source + ": marker map " + key + ": \"" + name + "\" is not in MARKER_NAMES");
    out = *i;
    if (std::find(used.begin(), used.end(), *i) == used.end()) used.push_back(*i);
    return core::ok_status();
  };
  const auto indices = [&](const std::vector<std::string>& names, const char* key, std::vector<std::size_t>& out) {
    out.assign(names.size(), 0);
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (auto st = index(names[i], key, out[i]); !st) return st;
    }
    return core::ok_status();
  };
  std::size_t shoulder = 0, elbow = 0;
  std::vector<std::size_t> wrist, back, tips, middles, object;
  for (core::Status st : {index(map.shoulder, "arm.shoulder", shoulder), index(map.elbow, "arm.elbow", elbow),
                          indices(map.wrist, "arm.wrist", wrist), indices(map.back, "hand.back", back),
                          indices(map.tips, "hand.tips", tips), indices(map.middles, "hand.middles", middles),
                          indices(map.object_markers, "object.markers", object)}) {
    if (!st) return st.error();
  }

  ImportReport report;
  report.source = take.source;
  for (std::size_t m : used) {
    const GapStats g = fill_short_gaps(take.tracks[m], map.max_gap_frames);
    report.gaps += g;
    if (g.gaps_filled + g.gaps_left == 0) continue;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %zu gaps interpolated (%zu frames); %zu gaps left (%zu frames): longer than %zu "
                  "frames or at an end of the take", take.names[m].c_str(), g.gaps_filled, g.frames_filled, g.gaps_left,
                  g.frames_left, map.max_gap_frames);
    report.gap_lines.push_back(buf);
  }

  std::vector<TakeFrame> frames(take.frames());
  const auto at = [&](std::size_t m, std::size_t i) { return take.tracks[m][i]; };
  for (std::size_t i = 0; i < frames.size(); ++i) {
    TakeFrame& f = frames[i];
    f.t_s = take.time_s[i];
    bool known = true;
    core::Vec3 w;
    for (std::size_t m : wrist) {
      if (!at(m, i)) known = false; else w += *at(m, i);
    }
    if (known) f.wrist_m = w * (1.0 / static_cast<double>(wrist.size()));
    std::vector<core::Vec3> obj;
    for (std::size_t m : object) {
      if (at(m, i)) obj.push_back(*at(m, i));
    }
    if (obj.size() == object.size()) f.object = object_box_from_markers(obj, map);
    bool all = f.wrist_m && f.object && at(shoulder, i) && at(elbow, i);
    MarkerHand h;
    for (std::size_t k = 0; k < 3 && all; ++k) {
      all = at(back[k], i).has_value();
      if (all) h.back[k] = *at(back[k], i);
    }
    for (std::size_t k = 0; k < kMarkerFingers && all; ++k) {
      all = at(tips[k], i) && at(middles[k], i);
      if (all) h.tips[k] = *at(tips[k], i), h.middles[k] = *at(middles[k], i);
    }
    if (!all) continue;
    f.usable = true;
    f.arm = {*at(shoulder, i), *at(elbow, i), *f.wrist_m};
    const auto angles = marker_hand_angles(h);
    f.hand_rad.assign(angles.begin(), angles.end());
    f.keypoints_m = marker_hand_keypoints(h);
  }

  ImportOptions options;
  options.take = map.take.empty() ? file_stem(take.source) : map.take;
  options.subject = map.subject;
  options.object_name = map.object_name;
  options.margin_m = map.margin_m;
  options.segment = map.segment;
  options.spread = map.spread;
  const auto& names = marker_hand_joint_names();
  options.joint_names.assign(names.begin(), names.end());
  return assemble_sequences(frames, take.frequency_hz, options, std::move(report));
}

core::Result<ImportResult> import_qualisys_files(const std::string& tsv_path, const std::string& map_path) {
  auto map = read_marker_map(map_path);
  if (!map) return map.error();
  auto take = read_qualisys_tsv(tsv_path);
  if (!take) return take.error();
  return import_qualisys(std::move(take.value()), *map);
}

}  // namespace graspd::importers
