// BVH reader for the kinematics tests (CMU motion-capture files shipped by Debian's assimp-testmodels).
#include "bvh_reader.hpp"

#include <fstream>
#include <sstream>

namespace graspd::testing {
namespace {

using core::Mat3;
using core::Vec3;

struct Parser {
  std::istream& in;
  std::string path;
  BvhMotion motion;
  std::size_t channels = 0;
  std::string err;

  bool fail(const std::string& what) {
    err = path + ": " + what;
    return false;
  }
  bool expect(const std::string& word) {
    std::string w;
    return (in >> w && w == word) || fail("expected '" + word + "', got '" + w + "'");
  }
  bool read_offset(Vec3& v) { return expect("OFFSET") && ((in >> v.x >> v.y >> v.z) || fail("bad OFFSET")); }

  bool read_channels(BvhJoint& j) {
    std::size_t n = 0;
    if (!expect("CHANNELS") || !(in >> n) || n > 6) return fail("bad CHANNELS in " + j.name);
    j.first_channel = channels;
    for (std::size_t i = 0; i < n; ++i) {
      std::string c;
      in >> c;
      static const std::pair<const char*, BvhChannel> names[] = {
          {"Xposition", BvhChannel::xpos}, {"Yposition", BvhChannel::ypos}, {"Zposition", BvhChannel::zpos},
          {"Xrotation", BvhChannel::xrot}, {"Yrotation", BvhChannel::yrot}, {"Zrotation", BvhChannel::zrot}};
      bool known = false;
      for (const auto& [name, ch] : names) {
        if (c == name) j.channels.push_back(ch), known = true;
      }
      if (!known) return fail("unknown channel '" + c + "' in " + j.name);
    }
    channels += n;
    return true;
  }

  // After "ROOT name" / "JOINT name": { OFFSET CHANNELS children }.
  bool read_joint(const std::string& name, int parent) {
    BvhJoint j;
    j.name = name;
    j.parent = parent;
    if (!expect("{") || !read_offset(j.offset) || !read_channels(j)) return false;
    const int self = static_cast<int>(motion.joints.size());
    motion.joints.push_back(j);
    std::string w;
    while (in >> w && w != "}") {
      if (w == "JOINT") {
        std::string child;
        in >> child;
        if (!read_joint(child, self)) return false;
      } else if (w == "End") {
        BvhJoint e;
        e.name = name + "/end";
        e.parent = self;
        if (!expect("Site") || !expect("{") || !read_offset(e.offset) || !expect("}")) return false;
        motion.joints.push_back(e);
      } else {
        return fail("unexpected '" + w + "' in " + name);
      }
    }
    return w == "}" || fail("unterminated joint " + name);
  }

  bool read_motion() {
    std::string w;
    std::size_t frames = 0;
    if (!expect("MOTION") || !expect("Frames:") || !(in >> frames)) return fail("bad Frames:");
    if (!expect("Frame") || !expect("Time:") || !(in >> motion.frame_time_s)) return fail("bad Frame Time:");
    motion.frames.assign(frames, std::vector<double>(channels));
    for (std::size_t f = 0; f < frames; ++f) {
      for (double& v : motion.frames[f]) {
        if (!(in >> v)) return fail("frame " + std::to_string(f) + " is short");
      }
    }
    return true;
  }
};

Mat3 axis_rotation(BvhChannel c, double deg) {
  const double rad = core::deg_to_rad(deg);
  if (c == BvhChannel::xrot) return core::rot_x(rad);
  if (c == BvhChannel::yrot) return core::rot_y(rad);
  return core::rot_z(rad);
}

}  // namespace

int BvhMotion::find(const std::string& name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<Vec3> BvhMotion::positions(std::size_t f) const {
  std::vector<Vec3> pos(joints.size());
  std::vector<Mat3> rot(joints.size());
  const std::vector<double>& row = frames[f];
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const BvhJoint& j = joints[i];
    Vec3 local = j.offset;
    Mat3 r;  // channels are applied in the listed order: R = R_first · R_second · R_third
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      const double v = row[j.first_channel + c];
      switch (j.channels[c]) {
        case BvhChannel::xpos: local.x += v; break;
        case BvhChannel::ypos: local.y += v; break;
        case BvhChannel::zpos: local.z += v; break;
        default: r = r * axis_rotation(j.channels[c], v);
      }
    }
    if (j.parent < 0) {
      pos[i] = local;
      rot[i] = r;
    } else {
      const auto p = static_cast<std::size_t>(j.parent);
      pos[i] = pos[p] + rot[p] * local;
      rot[i] = rot[p] * r;
    }
  }
  return pos;
}

core::Result<BvhMotion> read_bvh(const std::string& path) {
  std::ifstream file(path);
  if (!file) return core::make_error(path + ": cannot open");
  Parser p{file, path, {}, 0, {}};
  std::string root;
  if (!p.expect("HIERARCHY") || !p.expect("ROOT") || !(file >> root) || !p.read_joint(root, -1) || !p.read_motion()) {
    return core::make_error(p.err);
  }
  return std::move(p.motion);
}

}  // namespace graspd::testing
