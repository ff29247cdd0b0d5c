// CSV and BVH writers for fused frames.
#include "recorder/clip_export.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "core/geometry.hpp"
#include "recorder/clip_frame.hpp"

namespace graspd::recorder {
namespace {

using core::Vec3;

// Row-major 3x3 rotation; columns are the rotated frame's axes.
struct Mat3 {
  std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};
  double operator()(int r, int c) const { return m[static_cast<std::size_t>(r * 3 + c)]; }
  double& operator()(int r, int c) { return m[static_cast<std::size_t>(r * 3 + c)]; }
};

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = a(i, 0) * b(0, j) + a(i, 1) * b(1, j) + a(i, 2) * b(2, j);
  }
  return r;
}

Mat3 transpose(const Mat3& a) {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = a(j, i);
  }
  return r;
}

Vec3 apply(const Mat3& a, const Vec3& v) {
  return {a(0, 0) * v.x + a(0, 1) * v.y + a(0, 2) * v.z, a(1, 0) * v.x + a(1, 1) * v.y + a(1, 2) * v.z,
          a(2, 0) * v.x + a(2, 1) * v.y + a(2, 2) * v.z};
}

Mat3 from_columns(const Vec3& x, const Vec3& y, const Vec3& z) {
  Mat3 r;
  r.m = {x.x, y.x, z.x, x.y, y.y, z.y, x.z, y.z, z.z};
  return r;
}

// The smallest rotation taking unit vector a onto unit vector b (Rodrigues).
Mat3 swing(const Vec3& a, const Vec3& b) {
  const Vec3 axis = core::cross(a, b);
  const double s = core::norm(axis), c = core::dot(a, b);
  if (s < 1e-12) {
    if (c > 0) return Mat3{};
    // Opposite: half turn about any axis perpendicular to a.
    Vec3 p = std::abs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    p = core::unit_or_zero(p - a * core::dot(p, a));
    Mat3 r;
    r.m = {2 * p.x * p.x - 1, 2 * p.x * p.y, 2 * p.x * p.z, 2 * p.y * p.x, 2 * p.y * p.y - 1, 2 * p.y * p.z,
           2 * p.z * p.x, 2 * p.z * p.y, 2 * p.z * p.z - 1};
    return r;
  }
  const Vec3 k = axis * (1.0 / s);
  const double v = 1 - c;
  Mat3 r;
  r.m = {c + k.x * k.x * v, k.x * k.y * v - k.z * s, k.x * k.z * v + k.y * s,
         k.y * k.x * v + k.z * s, c + k.y * k.y * v, k.y * k.z * v - k.x * s,
         k.z * k.x * v - k.y * s, k.z * k.y * v + k.x * s, c + k.z * k.z * v};
  return r;
}

// R = Rz(a) Rx(b) Ry(c): the BVH channel order "Zrotation Xrotation Yrotation", in degrees.
std::array<double, 3> euler_zxy_deg(const Mat3& r) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  const double b = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  const double a = std::atan2(-r(0, 1), r(1, 1));
  const double c = std::atan2(-r(2, 0), r(2, 2));
  return {a * kDeg, b * kDeg, c * kDeg};
}

// Lab metres (Z up) to BVH centimetres (Y up).
Vec3 to_bvh(const Vec3& lab_m) { return Vec3{lab_m.x, lab_m.z, -lab_m.y} * 100.0; }

struct Pose {
  Vec3 shoulder, elbow, wrist;
  std::array<Vec3, 8> hand;  // 5 fingertips, 3 palm points
};

Pose pose_of(const v1::ClipFrame& c) {
  const fusion::FusedFrame f = from_clip_frame(c);  // a point the clip lacks is 0
  Pose p{to_bvh(f.shoulder), to_bvh(f.elbow), to_bvh(f.wrist), {}};
  for (std::size_t i = 0; i < 5; ++i) p.hand[i] = to_bvh(f.fingertips[i]);
  for (std::size_t i = 0; i < 3; ++i) p.hand[5 + i] = to_bvh(f.palm[i]);
  return p;
}

constexpr Vec3 kDown{0, -1, 0};

// The hand's orientation: -Y along wrist → palm centroid, Z along the palm normal; the forearm's when degenerate.
Mat3 hand_frame(const Pose& p, const Mat3& forearm) {
  const Vec3 centroid = (p.hand[5] + p.hand[6] + p.hand[7]) * (1.0 / 3.0);
  const Vec3 y = core::unit_or_zero(p.wrist - centroid);
  Vec3 n = core::cross(p.hand[6] - p.hand[5], p.hand[7] - p.hand[5]);
  n = core::unit_or_zero(n - y * core::dot(n, y));
  if (core::norm(y) == 0.0 || core::norm(n) == 0.0) return forearm;
  return from_columns(core::cross(y, n), y, n);
}

void write_rotation(std::ostream& out, const Mat3& local) {
  const auto e = euler_zxy_deg(local);
  out << fmt::format(" {:.6f} {:.6f} {:.6f}", e[0], e[1], e[2]);
}

void write_bvh_frame(std::ostream& out, const Pose& p) {
  const Mat3 rs = swing(kDown, core::unit_or_zero(p.elbow - p.shoulder));
  const Mat3 re = mul(swing(apply(rs, kDown), core::unit_or_zero(p.wrist - p.elbow)), rs);
  const Mat3 rw = hand_frame(p, re);
  out << fmt::format("{:.6f} {:.6f} {:.6f}", p.shoulder.x, p.shoulder.y, p.shoulder.z);
  write_rotation(out, rs);
  write_rotation(out, mul(transpose(rs), re));
  write_rotation(out, mul(transpose(re), rw));
  const Mat3 rw_t = transpose(rw);
  for (const Vec3& k : p.hand) {
    const Vec3 local = apply(rw_t, k - p.wrist);
    out << fmt::format(" {:.6f} {:.6f} {:.6f}", local.x, local.y, local.z);
  }
  out << '\n';
}

void write_bvh_hierarchy(std::ostream& out, const Pose& first) {
  const double upper = core::distance(first.elbow, first.shoulder);
  const double forearm = core::distance(first.wrist, first.elbow);
  out << "HIERARCHY\nROOT Shoulder\n{\n  OFFSET 0.000000 0.000000 0.000000\n"
         "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      << fmt::format("  JOINT Elbow\n  {{\n    OFFSET 0.000000 {:.6f} 0.000000\n", -upper)
      << "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      << fmt::format("    JOINT Wrist\n    {{\n      OFFSET 0.000000 {:.6f} 0.000000\n", -forearm)
      << "      CHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (const char* name : kBvhHandJoints) {
    out << "      JOINT " << name << "\n      {\n        OFFSET 0.000000 0.000000 0.000000\n"
        << "        CHANNELS 3 Xposition Yposition Zposition\n"
        << "        End Site\n        {\n          OFFSET 0.000000 -1.000000 0.000000\n        }\n      }\n";
  }
  out << "    }\n  }\n}\n";
}

void csv_values(std::ostream& out, const google::protobuf::RepeatedField<double>& v, int n) {
  for (int i = 0; i < n; ++i) out << ',' << (i < v.size() ? fmt::format("{:.9g}", v[i]) : std::string());
}

}  // namespace

void write_csv(std::ostream& out, const std::vector<v1::ClipFrame>& frames) {
  const int sensors = frames.empty() ? 0 : frames.front().hand_rad_size();
  out << "t_ns";
  for (const char* joint : {"shoulder", "elbow", "wrist"}) {
    for (const char* axis : {"x", "y", "z"}) out << ',' << joint << '_' << axis;
  }
  for (int f = 0; f < 5; ++f) {
    for (const char* axis : {"x", "y", "z"}) out << ",fingertip" << f << '_' << axis;
  }
  for (int p = 0; p < 3; ++p) {
    for (const char* axis : {"x", "y", "z"}) out << ",palm" << p << '_' << axis;
  }
  for (int s = 0; s < sensors; ++s) out << ",hand_rad" << s;
  out << ",cf,stale\n";
  for (const auto& f : frames) {
    out << f.t_ns();
    csv_values(out, f.shoulder(), 3);
    csv_values(out, f.elbow(), 3);
    csv_values(out, f.wrist(), 3);
    csv_values(out, f.fingertips(), 15);
    csv_values(out, f.palm(), 9);
    csv_values(out, f.hand_rad(), sensors);
    out << ',' << fmt::format("{:.9g}", f.cf()) << ',' << (f.stale() ? 1 : 0) << '\n';
  }
}

void write_bvh(std::ostream& out, const std::vector<v1::ClipFrame>& frames) {
  const Pose first = frames.empty() ? Pose{} : pose_of(frames.front());
  write_bvh_hierarchy(out, first);
  double frame_time_s = 1.0 / 120.0;
  if (frames.size() > 1) {
    frame_time_s = static_cast<double>(frames.back().t_ns() - frames.front().t_ns()) / 1e9 /
                   static_cast<double>(frames.size() - 1);
  }
  out << fmt::format("MOTION\nFrames: {}\nFrame Time: {:.9f}\n", frames.size(), frame_time_s);
  for (const auto& f : frames) write_bvh_frame(out, pose_of(f));
}

}  // namespace graspd::recorder
