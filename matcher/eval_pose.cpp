// Rigid fit of the hand-model frame to recorded keypoints (Horn 1987, closed form with unit quaternions).
#include "matcher/eval_pose.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/rotation.hpp"

namespace graspd::matcher {

namespace {

using Mat4 = std::array<std::array<double, 4>, 4>;

// Eigenvector of the largest eigenvalue of a symmetric 4×4 matrix (cyclic Jacobi rotations).
std::array<double, 4> top_eigenvector(Mat4 a) {
  Mat4 v{};
  for (int i = 0; i < 4; ++i) v[i][i] = 1.0;
  for (int sweep = 0; sweep < 64; ++sweep) {
    double off = 0.0;
    for (int p = 0; p < 4; ++p) {
      for (int q = p + 1; q < 4; ++q) off += a[p][q] * a[p][q];
    }
    if (off < 1e-30) break;
    for (int p = 0; p < 4; ++p) {
      for (int q = p + 1; q < 4; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 4; ++k) {  // a ← a·J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 4; ++k) {  // a ← Jᵀ·a
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 4; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  int best = 0;
  for (int i = 1; i < 4; ++i) {
    if (a[i][i] > a[best][best]) best = i;
  }
  return {v[0][best], v[1][best], v[2][best], v[3][best]};
}

core::Mat3 rotation_of(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  core::Mat3 r;
  r.m = {{{w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)},
          {2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)},
          {2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z}}};
  return r;
}

core::Vec3 centroid(std::span<const core::Vec3> p) {
  core::Vec3 c{};
  for (const core::Vec3& v : p) c += v;
  return p.empty() ? c : c * (1.0 / static_cast<double>(p.size()));
}

}  // namespace

FittedWrist fit_wrist_frame(std::span<const core::Vec3> local, std::span<const core::Vec3> lab, core::Hand hand) {
  // A left hand's frame is the mirror image: fit a rotation to the local points mirrored in x, then mirror back.
  const double mirror = hand == core::Hand::left ? -1.0 : 1.0;
  const std::size_t n = std::min(local.size(), lab.size());
  std::array<core::Vec3, 32> a{};
  const std::size_t m = std::min<std::size_t>(n, a.size());
  for (std::size_t i = 0; i < m; ++i) a[i] = {mirror * local[i].x, local[i].y, local[i].z};
  const core::Vec3 ca = centroid(std::span(a.data(), m)), cb = centroid(lab.first(m));
  double s[3][3] = {};
  for (std::size_t i = 0; i < m; ++i) {
    const core::Vec3 p = a[i] - ca, q = lab[i] - cb;
    const double pv[3] = {p.x, p.y, p.z}, qv[3] = {q.x, q.y, q.z};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) s[r][c] += pv[r] * qv[c];
    }
  }
  const double sxx = s[0][0], sxy = s[0][1], sxz = s[0][2], syx = s[1][0], syy = s[1][1], syz = s[1][2];
  const double szx = s[2][0], szy = s[2][1], szz = s[2][2];
  const Mat4 nm = {{{sxx + syy + szz, syz - szy, szx - sxz, sxy - syx},
                    {syz - szy, sxx - syy - szz, sxy + syx, szx + sxz},
                    {szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy},
                    {sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz}}};
  const core::Mat3 r = rotation_of(top_eigenvector(nm));
  FittedWrist out;
  out.frame.radial = r.col(0) * mirror;
  out.frame.palmar = r.col(1);
  out.frame.distal = r.col(2);
  out.frame.origin = cb - r * ca;
  double sum = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const core::Vec3 d = out.frame.to_lab(local[i]) - lab[i];
    sum += core::dot(d, d);
  }
  out.rms_m = m ? std::sqrt(sum / static_cast<double>(m)) : 0.0;
  return out;
}

FittedWrist fit_recorded_wrist(std::span<const double> angles_rad, const std::array<core::Vec3, kKeypoints>& lab,
                               double hand_m, core::Hand hand) {
  const core::HandKeypoints k = core::hand_keypoints_local(core::expand_to_22(angles_rad), hand_m);
  std::array<core::Vec3, kKeypoints> local;
  for (std::size_t i = 0; i < core::kFingers; ++i) local[i] = k.fingertips[i];
  for (std::size_t i = 0; i < core::kPalmPoints; ++i) local[core::kFingers + i] = k.palm[i];
  return fit_wrist_frame(local, lab, hand);
}

}  // namespace graspd::matcher
