// BVH import: the joint map, per-frame forward kinematics, finger angles and tips, then the shared assembly.
#include "importers/bvh_import.hpp"

#include <cstdio>

#include "importers/map_reader.hpp"

namespace graspd::importers {
namespace {

constexpr std::array<const char*, 5> kFingerKeys = {"hand.thumb", "hand.index", "hand.middle", "hand.ring",
                                                    "hand.little"};

core::Vec3 axis_from(const MapReader& r, const std::string& a) {
  if (a == "x" || a == "-x") return core::Vec3{1, 0, 0} * (a[0] == '-' ? -1.0 : 1.0);
  if (a == "y" || a == "-y") return core::Vec3{0, 1, 0} * (a[0] == '-' ? -1.0 : 1.0);
  if (a == "z" || a == "-z") return core::Vec3{0, 0, 1} * (a[0] == '-' ? -1.0 : 1.0);
  r.fail("hand.flexion_axis", "expected \"x\", \"y\", \"z\", \"-x\", \"-y\" or \"-z\"");
}

// The joints of the wrist's subtree, for the message when the map's fingers are not in the file.
std::string hand_children(const BvhSkeleton& s, const std::string& wrist) {
  auto w = s.index_of(wrist);
  if (!w) return "";
  std::string out;
  for (int c : s.joints[*w].children) out += (out.empty() ? "" : ", ") + s.joints[static_cast<std::size_t>(c)].name;
  return out.empty() ? "none" : out;
}

}  // namespace

core::Result<JointMap> read_joint_map(const std::string& path) {
  try {
    MapReader r(path);
    JointMap m;
    m.take = r.opt_string("take.name").value_or("");
    m.subject = r.string("take.subject");
    m.unit_m = r.opt_number("take.unit_m").value_or(m.unit_m);
    if (!(m.unit_m > 0)) r.fail("take.unit_m", "must be > 0 (metres per BVH length unit)");
    const std::string up = r.opt_string("take.up").value_or("y");
    if (up != "y" && up != "z") r.fail("take.up", "expected \"y\" or \"z\"");
    m.y_up = up == "y";
    m.shoulder = r.string("arm.shoulder");
    m.elbow = r.string("arm.elbow");
    m.wrist = r.string("arm.wrist");
    for (std::size_t f = 0; f < 5; ++f) m.fingers[f] = r.strings(kFingerKeys[f]);
    const auto palm = r.opt_strings("hand.palm", 3);
    m.palm = palm ? std::array<std::string, 3>{(*palm)[0], (*palm)[1], (*palm)[2]}
                  : std::array<std::string, 3>{m.fingers[1][0], m.fingers[4][0], m.wrist};
    m.flexion_axis = axis_from(r, r.opt_string("hand.flexion_axis").value_or("x"));
    m.spread = read_spread(r);
    m.object_name = r.string("object.name");
    const auto centre = r.opt_vec3("object.center_m");
    if (!centre) r.fail("object.center_m", "missing key (the object's centre, lab frame, metres)");
    const auto size = r.opt_vec3("object.size_m");
    if (!size) r.fail("object.size_m", "missing key (the object's box edges, metres)");
    if (size->x < 0 || size->y < 0 || size->z < 0) r.fail("object.size_m", "sizes must be >= 0");
    m.object = {*centre, *size, r.opt_number("object.margin_m").value_or(0.0)};
    if (auto why = matcher::margin_problem(m.object.margin_m)) r.fail("object.margin_m", std::string(*why));
    m.segment = read_segment(r);
    return m;
  } catch (const MapError& e) {
    return core::make_error(e.message);
  }
}

core::Vec3 bvh_to_lab(const core::Vec3& p, const JointMap& map) {
  const core::Vec3 q = map.y_up ? core::Vec3{p.x, -p.z, p.y} : p;  // Y up → Z up: +90° about X
  return q * map.unit_m;
}

namespace {

// The map's names as joint indices of the file.
struct JointIndices {
  std::size_t shoulder = 0, elbow = 0, wrist = 0;
  std::array<std::vector<std::size_t>, 5> fingers;
  std::array<std::size_t, 3> palm{};
  std::vector<std::string> names;  // the finger joints in hand-angle order
};

core::Result<JointIndices> resolve(const BvhSkeleton& s, const JointMap& map) {
  JointIndices ix;
  const auto joint = [&](const std::string& name, const char* key, std::size_t& out) -> core::Status {
    auto i = s.index_of(name);
    if (!i) return core::make_error(s.source + ": joint map " + key + ": \"" + name + "\" is not a joint of the file");
    out = *i;
    return core::ok_status();
  };
  for (core::Status st : {joint(map.shoulder, "arm.shoulder", ix.shoulder), joint(map.elbow, "arm.elbow", ix.elbow),
                          joint(map.wrist, "arm.wrist", ix.wrist)}) {
    if (!st) return st.error();
  }
  for (std::size_t f = 0; f < 5; ++f) {
    for (const std::string& name : map.fingers[f]) {
      auto i = s.index_of(name);
      if (!i) {
        return core::make_error(s.source + ": joint map " + kFingerKeys[f] + ": \"" + name +
                                "\" is not a joint of the file. graspd imports hands with per-finger joints only; the "
                                "joints under " +
                                map.wrist + " are: " + hand_children(s, map.wrist) +
                                " (a file without finger joints has no hand to import)");
      }
      ix.fingers[f].push_back(*i);
      ix.names.push_back(name);
    }
  }
  for (std::size_t k = 0; k < 3; ++k) {
    if (auto st = joint(map.palm[k], "hand.palm", ix.palm[k]); !st) return st.error();
  }
  return ix;
}

// Frame i by forward kinematics: every joint is known in every BVH frame, so every frame is usable.
TakeFrame take_frame(const BvhSkeleton& s, const JointIndices& ix, const JointMap& map, std::size_t i) {
  const BvhPose p = bvh_pose(s, i);
  TakeFrame f;
  f.t_s = static_cast<double>(i) * s.frame_time_s;
  f.usable = true;
  f.arm = {bvh_to_lab(p.position[ix.shoulder], map), bvh_to_lab(p.position[ix.elbow], map),
           bvh_to_lab(p.position[ix.wrist], map)};
  f.wrist_m = f.arm.wrist_m;
  f.object = map.object;
  std::array<core::Vec3, matcher::kKeypoints> k;
  for (std::size_t g = 0; g < 5; ++g) {
    for (std::size_t j : ix.fingers[g]) f.hand_rad.push_back(twist_angle(p.local[j], map.flexion_axis));
    k[g] = bvh_to_lab(p.end_site(s, ix.fingers[g].back()), map);
  }
  for (std::size_t q = 0; q < 3; ++q) k[5 + q] = bvh_to_lab(p.position[ix.palm[q]], map);
  f.keypoints_m = k;
  return f;
}

}  // namespace

core::Result<ImportResult> import_bvh(const BvhSkeleton& s, const JointMap& map) {
  auto ix = resolve(s, map);
  if (!ix) return ix.error();
  ImportReport report;
  report.source = s.source;
  for (std::size_t f = 0; f < 5; ++f) {
    if (!s.joints[ix->fingers[f].back()].end_site) {
      report.notes.push_back(std::string(kFingerKeys[f]) + ": " + s.joints[ix->fingers[f].back()].name +
                             " has no End Site: its fingertip keypoint is that joint");
    }
  }
  std::vector<TakeFrame> frames;
  frames.reserve(s.motion.size());
  for (std::size_t i = 0; i < s.motion.size(); ++i) frames.push_back(take_frame(s, *ix, map, i));

  ImportOptions options;
  options.take = map.take.empty() ? file_stem(s.source) : map.take;
  options.subject = map.subject;
  options.object_name = map.object_name;
  options.margin_m = map.object.margin_m;
  options.segment = map.segment;
  options.spread = map.spread;
  options.joint_names = ix->names;
  return assemble_sequences(frames, 1.0 / s.frame_time_s, options, std::move(report));
}

core::Result<ImportResult> import_bvh_files(const std::string& bvh_path, const std::string& map_path) {
  auto map = read_joint_map(map_path);
  if (!map) return map.error();
  auto s = read_bvh(bvh_path);
  if (!s) return s.error();
  return import_bvh(*s, *map);
}

}  // namespace graspd::importers
