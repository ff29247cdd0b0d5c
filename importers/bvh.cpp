// BVH reader (a whitespace token stream that keeps line numbers) and forward kinematics.
#include "importers/bvh.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <utility>

namespace graspd::importers {
namespace {

struct Token {
  std::string_view text;
  std::size_t line;
};

class Tokens {
 public:
  Tokens(std::string text, std::string source) : text_(std::move(text)), source_(std::move(source)) {
    std::size_t line = 1;
    for (std::size_t i = 0; i < text_.size();) {
      const char c = text_[i];
      if (c == '\n') ++line;
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < text_.size() && text_[j] != ' ' && text_[j] != '\t' && text_[j] != '\r' && text_[j] != '\n') ++j;
      toks_.push_back({std::string_view(text_).substr(i, j - i), line});
      i = j;
    }
  }
  bool done() const { return pos_ >= toks_.size(); }
  const Token& peek() const { return done() ? end_ : toks_[pos_]; }
  const Token& next() { return done() ? end_ : toks_[pos_++]; }
  std::size_t line() const { return done() ? (toks_.empty() ? 1 : toks_.back().line) : toks_[pos_].line; }
  core::Error error(const std::string& what) const {
    return core::make_error(source_ + " line " + std::to_string(line()) + ": " + what);
  }
  std::size_t remaining() const { return toks_.size() - pos_; }

 private:
  std::string text_, source_;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  Token end_{"", 0};
};

struct Fail {
  core::Error e;
};

constexpr int kMaxDepth = 256;  // a hierarchy deeper than any skeleton: refused, not recursed into

void expect(Tokens& t, std::string_view word) {
  if (t.peek().text != word) {
    throw Fail{t.error("expected \"" + std::string(word) + "\", got \"" + std::string(t.peek().text) + "\"")};
  }
  t.next();
}

double number(Tokens& t, const char* what) {
  const Token& k = t.peek();
  double v = 0.0;
  const auto [p, ec] = std::from_chars(k.text.data(), k.text.data() + k.text.size(), v);
  if (k.text.empty() || ec != std::errc() || p != k.text.data() + k.text.size() || !std::isfinite(v)) {
    throw Fail{t.error(std::string("expected a number (") + what + "), got \"" + std::string(k.text) + "\"")};
  }
  t.next();
  return v;
}

core::Vec3 offset(Tokens& t) {
  expect(t, "OFFSET");
  const double x = number(t, "OFFSET x"), y = number(t, "OFFSET y"), z = number(t, "OFFSET z");
  return {x, y, z};
}

BvhChannel channel(Tokens& t) {
  static constexpr std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::x_position}, {"Yposition", BvhChannel::y_position},
      {"Zposition", BvhChannel::z_position}, {"Xrotation", BvhChannel::x_rotation},
      {"Yrotation", BvhChannel::y_rotation}, {"Zrotation", BvhChannel::z_rotation}};
  for (const auto& [name, c] : kNames) {
    if (t.peek().text == name) {
      t.next();
      return c;
    }
  }
  throw Fail{t.error("unknown channel \"" + std::string(t.peek().text) + "\"")};
}

// JOINT/ROOT name { OFFSET, CHANNELS, then JOINT or End Site blocks } — the keyword already read.
void joint(Tokens& t, BvhSkeleton& s, int parent, int depth) {
  if (depth > kMaxDepth) throw Fail{t.error("joints nested deeper than " + std::to_string(kMaxDepth))};
  BvhJoint j;
  if (t.peek().text.empty() || t.peek().text == "{") throw Fail{t.error("expected a joint name")};
  j.name = std::string(t.next().text);
  j.parent = parent;
  expect(t, "{");
  j.offset = offset(t);
  if (t.peek().text == "CHANNELS") {
    t.next();
    const double n = number(t, "channel count");
    if (n < 0 || n > 6 || n != std::floor(n)) throw Fail{t.error("CHANNELS: expected 0 to 6 channels")};
    for (int i = 0; i < static_cast<int>(n); ++i) j.channels.push_back(channel(t));
  }
  j.first_channel = s.channel_count;
  s.channel_count += j.channels.size();
  const int self = static_cast<int>(s.joints.size());
  s.joints.push_back(std::move(j));
  if (parent >= 0) s.joints[static_cast<std::size_t>(parent)].children.push_back(self);
  while (t.peek().text != "}") {
    if (t.done()) throw Fail{t.error("unexpected end of file inside joint \"" + s.joints[self].name + "\"")};
    if (t.peek().text == "JOINT") {
      t.next();
      joint(t, s, self, depth + 1);
    } else if (t.peek().text == "End") {
      t.next();
      expect(t, "Site");
      expect(t, "{");
      s.joints[static_cast<std::size_t>(self)].end_site = offset(t);
      expect(t, "}");
    } else {
      throw Fail{t.error("expected JOINT, End Site or \"}\", got \"" + std::string(t.peek().text) + "\"")};
    }
  }
  t.next();
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

core::Mat3 axis_rotation(BvhChannel c, double deg) {
  const double r = core::deg_to_rad(deg);
  if (c == BvhChannel::x_rotation) return core::rot_x(r);
  if (c == BvhChannel::y_rotation) return core::rot_y(r);
  return core::rot_z(r);
}

}  // namespace

std::optional<std::size_t> BvhSkeleton::index_of(std::string_view name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return i;
  }
  return std::nullopt;
}

core::Result<BvhSkeleton> parse_bvh(std::istream& in, const std::string& source) {
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return core::make_error(source + ": read error");
  Tokens t(std::move(text), source);
  BvhSkeleton s;
  s.source = source;
  try {
    expect(t, "HIERARCHY");
    expect(t, "ROOT");
    joint(t, s, -1, 0);
    if (t.peek().text == "ROOT") throw Fail{t.error("a second ROOT: one skeleton per file is read")};
    expect(t, "MOTION");
    expect(t, "Frames:");
    const double frames = number(t, "frame count");
    if (frames < 0 || frames != std::floor(frames)) throw Fail{t.error("Frames: expected a whole number")};
    expect(t, "Frame");
    expect(t, "Time:");
    s.frame_time_s = number(t, "frame time");
    if (!(s.frame_time_s > 0)) throw Fail{t.error("Frame Time: expected a positive number of seconds")};
    if (s.channel_count == 0) return core::make_error(source + ": HIERARCHY: no joint has CHANNELS");
    const double values = static_cast<double>(t.remaining());
    if (frames * static_cast<double>(s.channel_count) > values) {
      return core::make_error(source + ": MOTION: Frames says " + number_text(frames) + " frames of " +
                              std::to_string(s.channel_count) + " channels, the file holds " +
                              std::to_string(t.remaining()) + " values");
    }
    const auto n = static_cast<std::size_t>(frames);
    s.motion.assign(n, std::vector<double>(s.channel_count));
    for (std::size_t f = 0; f < n; ++f) {
      for (std::size_t c = 0; c < s.channel_count; ++c) s.motion[f][c] = number(t, "motion value");
    }
    if (!t.done()) throw Fail{t.error("more values than Frames × channels")};
  } catch (const Fail& f) {
    return f.e;
  }
  return s;
}

core::Result<BvhSkeleton> read_bvh(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open for reading: " + std::strerror(errno), errno);
  return parse_bvh(in, path);
}

BvhPose bvh_pose(const BvhSkeleton& s, std::size_t frame) {
  BvhPose p;
  const std::size_t n = s.joints.size();
  p.rotation.resize(n);
  p.position.resize(n);
  p.local.resize(n);
  const std::vector<double>& row = s.motion[frame];
  for (std::size_t i = 0; i < n; ++i) {
    const BvhJoint& j = s.joints[i];
    core::Vec3 translation = j.offset;
    core::Mat3 r;
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      const double v = row[j.first_channel + c];
      switch (j.channels[c]) {
        case BvhChannel::x_position: translation.x += v; break;
        case BvhChannel::y_position: translation.y += v; break;
        case BvhChannel::z_position: translation.z += v; break;
        default: r = r * axis_rotation(j.channels[c], v); break;
      }
    }
    p.local[i] = r;
    if (j.parent < 0) {
      p.position[i] = translation;
      p.rotation[i] = r;
    } else {
      const auto parent = static_cast<std::size_t>(j.parent);
      p.position[i] = p.position[parent] + p.rotation[parent] * translation;
      p.rotation[i] = p.rotation[parent] * r;
    }
  }
  return p;
}

core::Vec3 BvhPose::end_site(const BvhSkeleton& s, std::size_t joint) const {
  const auto& e = s.joints[joint].end_site;
  return e ? position[joint] + rotation[joint] * *e : position[joint];
}

double twist_angle(const core::Mat3& r, const core::Vec3& axis) {
  // Quaternion of r (Shepperd's method for the largest component), then twist = 2·atan2(q_v · axis, q_w).
  const auto& m = r.m;
  const double tr = m[0][0] + m[1][1] + m[2][2];
  double w, x, y, z;
  if (tr > 0) {
    const double k = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * k, x = (m[2][1] - m[1][2]) / k, y = (m[0][2] - m[2][0]) / k, z = (m[1][0] - m[0][1]) / k;
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double k = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2;
    w = (m[2][1] - m[1][2]) / k, x = 0.25 * k, y = (m[0][1] + m[1][0]) / k, z = (m[0][2] + m[2][0]) / k;
  } else if (m[1][1] > m[2][2]) {
    const double k = std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2;
    w = (m[0][2] - m[2][0]) / k, x = (m[0][1] + m[1][0]) / k, y = 0.25 * k, z = (m[1][2] + m[2][1]) / k;
  } else {
    const double k = std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2;
    w = (m[1][0] - m[0][1]) / k, x = (m[0][2] + m[2][0]) / k, y = (m[1][2] + m[2][1]) / k, z = 0.25 * k;
  }
  const double along = x * axis.x + y * axis.y + z * axis.z;
  double a = 2.0 * std::atan2(along, w);
  if (a > core::kPi) a -= 2 * core::kPi;
  if (a <= -core::kPi) a += 2 * core::kPi;
  return a;
}

}  // namespace graspd::importers
