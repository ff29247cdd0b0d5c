// Qualisys import: map → marker indices, gap filling, per-frame arm / hand / object, then the shared assembly.
#include "importers/qualisys_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "importers/map_reader.hpp"
#include "importers/marker_hand.hpp"

namespace graspd::importers {
namespace {}  // namespace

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
    m.spread = read_spread(r);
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
    m.segment = read_segment(r);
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

namespace {

// The map's names as marker indices of the take; `used` lists each marker once, for gap filling.
struct MarkerIndices {
  std::size_t shoulder = 0, elbow = 0;
  std::vector<std::size_t> wrist, back, tips, middles, object;
  std::vector<std::size_t> used;
};

core::Result<MarkerIndices> resolve(const MarkerTake& take, const MarkerMap& map) {
  MarkerIndices ix;
  const auto index = [&](const std::string& name, const char* key, std::size_t& out) -> core::Status {
    auto i = take.index_of(name);
    if (!i) return core::make_error(take.source + ": marker map " + key + ": \"" + name + "\" is not in MARKER_NAMES");
    out = *i;
    if (std::find(ix.used.begin(), ix.used.end(), *i) == ix.used.end()) ix.used.push_back(*i);
    return core::ok_status();
  };
  const auto indices = [&](const std::vector<std::string>& names, const char* key, std::vector<std::size_t>& out) {
    out.assign(names.size(), 0);
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (auto st = index(names[i], key, out[i]); !st) return st;
    }
    return core::ok_status();
  };
  for (core::Status st : {index(map.shoulder, "arm.shoulder", ix.shoulder), index(map.elbow, "arm.elbow", ix.elbow),
                          indices(map.wrist, "arm.wrist", ix.wrist), indices(map.back, "hand.back", ix.back),
                          indices(map.tips, "hand.tips", ix.tips), indices(map.middles, "hand.middles", ix.middles),
                          indices(map.object_markers, "object.markers", ix.object)}) {
    if (!st) return st.error();
  }
  return ix;
}

// Fills each used marker's short gaps, counting them per marker and in total.
void fill_gaps(MarkerTake& take, const MarkerIndices& ix, std::size_t max_gap_frames, ImportReport& report) {
  for (std::size_t m : ix.used) {
    const GapStats g = fill_short_gaps(take.tracks[m], max_gap_frames);
    report.gaps += g;
    if (g.gaps_filled + g.gaps_left == 0) continue;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s: %zu gaps interpolated (%zu frames); %zu gaps left (%zu frames): longer than %zu "
                  "frames or at an end of the take",
                  take.names[m].c_str(), g.gaps_filled, g.frames_filled, g.gaps_left, g.frames_left, max_gap_frames);
    report.gap_lines.push_back(buf);
  }
}

// Frame i: the wrist and the object whenever their markers are there; arm and hand only when every mapped
// marker is.
TakeFrame take_frame(const MarkerTake& take, const MarkerIndices& ix, const MarkerMap& map, std::size_t i) {
  const auto at = [&](std::size_t m) { return take.tracks[m][i]; };
  TakeFrame f;
  f.t_s = take.time_s[i];
  core::Vec3 w;
  bool known = true;
  for (std::size_t m : ix.wrist) {
    known = known && at(m).has_value();
    if (known) w += *at(m);
  }
  if (known) f.wrist_m = w * (1.0 / static_cast<double>(ix.wrist.size()));
  std::vector<core::Vec3> obj;
  for (std::size_t m : ix.object) {
    if (at(m)) obj.push_back(*at(m));
  }
  if (obj.size() == ix.object.size()) f.object = object_box_from_markers(obj, map);
  if (!f.wrist_m || !f.object || !at(ix.shoulder) || !at(ix.elbow)) return f;
  MarkerHand h;
  for (std::size_t k = 0; k < 3; ++k) {
    if (!at(ix.back[k])) return f;
    h.back[k] = *at(ix.back[k]);
  }
  for (std::size_t k = 0; k < kMarkerFingers; ++k) {
    if (!at(ix.tips[k]) || !at(ix.middles[k])) return f;
    h.tips[k] = *at(ix.tips[k]);
    h.middles[k] = *at(ix.middles[k]);
  }
  f.usable = true;
  f.arm = {*at(ix.shoulder), *at(ix.elbow), *f.wrist_m};
  const auto angles = marker_hand_angles(h);
  f.hand_rad.assign(angles.begin(), angles.end());
  f.keypoints_m = marker_hand_keypoints(h);
  return f;
}

}  // namespace

core::Result<ImportResult> import_qualisys(MarkerTake take, const MarkerMap& map) {
  auto ix = resolve(take, map);
  if (!ix) return ix.error();
  ImportReport report;
  report.source = take.source;
  fill_gaps(take, *ix, map.max_gap_frames, report);
  std::vector<TakeFrame> frames;
  frames.reserve(take.frames());
  for (std::size_t i = 0; i < take.frames(); ++i) frames.push_back(take_frame(take, *ix, map, i));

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
