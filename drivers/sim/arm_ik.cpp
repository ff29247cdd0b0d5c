// Damped-least-squares arm IK on core's forward kinematics, with a numerical Jacobian (see arm_ik.hpp).
#include "drivers/sim/arm_ik.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace graspd::drivers::sim {
namespace {

using core::ArmAxis;
using core::Vec3;

constexpr std::array<ArmAxis, 4> kSolved = {ArmAxis::shoulder_flexion, ArmAxis::shoulder_abduction,
                                            ArmAxis::shoulder_rotation, ArmAxis::elbow_flexion};
using Vec4 = std::array<double, 4>;
using Mat4 = std::array<Vec4, 4>;

// A left arm is the mirror image of a right arm through the shoulder's sagittal plane.
Vec3 to_right_space(const Vec3& p, const Vec3& shoulder, core::Hand hand) {
  if (hand == core::Hand::right) return p;
  return {2.0 * shoulder.x - p.x, p.y, p.z};
}

double wrap_pi(double a) { return std::remainder(a, 2.0 * core::kPi); }

Vec4 task(const core::ArmGeometry& arm, core::Hand hand, const core::ArmAngles& q, double weight) {
  const core::ArmPose p = core::arm_forward_kinematics(arm, hand, q);
  return {p.wrist.x, p.wrist.y, p.wrist.z, weight * swivel_angle(p, hand)};
}

// Solves A x = b for a 4×4 system (Gaussian elimination with partial pivoting); A is well conditioned here
// because of the damping term.
Vec4 solve4(Mat4 a, Vec4 b) {
  for (int c = 0; c < 4; ++c) {
    int piv = c;
    for (int r = c + 1; r < 4; ++r) {
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    }
    std::swap(a[c], a[piv]);
    std::swap(b[c], b[piv]);
    for (int r = c + 1; r < 4; ++r) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < 4; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  Vec4 x{};
  for (int r = 3; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < 4; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return x;
}

// One DLS step: Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e.
Vec4 dls_step(const Mat4& j, const Vec4& e, double lambda) {
  Mat4 jjt{};
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      double s = 0.0;
      for (int k = 0; k < 4; ++k) s += j[r][k] * j[c][k];
      jjt[r][c] = s + (r == c ? lambda * lambda : 0.0);
    }
  }
  const Vec4 y = solve4(jjt, e);
  Vec4 dq{};
  for (int k = 0; k < 4; ++k) {
    for (int r = 0; r < 4; ++r) dq[k] += j[r][k] * y[r];
  }
  return dq;
}

}  // namespace

double swivel_angle(const core::ArmPose& pose, core::Hand hand) {
  const Vec3 s = pose.shoulder;
  const Vec3 e = to_right_space(pose.elbow, s, hand);
  const Vec3 w = to_right_space(pose.wrist, s, hand);
  const Vec3 u = core::unit_or_zero(w - s);
  const Vec3 pole = core::unit_or_zero(core::elbow_pole(s, e, w));
  const Vec3 ref0 = core::unit_or_zero(Vec3{0.0, 0.5, -1.0});
  const Vec3 ref = core::unit_or_zero(ref0 - u * core::dot(ref0, u));
  return std::atan2(core::dot(core::cross(ref, pole), u), core::dot(ref, pole));
}

IkResult solve_arm_ik(const core::ArmGeometry& arm, core::Hand hand, const Vec3& wrist, double swivel_rad,
                      const core::ArmAngles& seed, const IkOptions& options) {
  IkResult r;
  r.angles = seed;
  const double w = options.swivel_weight_m;
  const Vec4 goal = {wrist.x, wrist.y, wrist.z, w * swivel_rad};
  constexpr double h = 1e-7;
  for (r.iterations = 0; r.iterations < options.max_iterations; ++r.iterations) {
    const Vec4 f = task(arm, hand, r.angles, w);
    Vec4 e{};
    double err2 = 0.0;
    for (int i = 0; i < 4; ++i) e[i] = goal[i] - f[i];
    e[3] = w * wrap_pi((goal[3] - f[3]) / w);
    for (double v : e) err2 += v * v;
    if (std::sqrt(err2) < options.tolerance_m) break;
    Mat4 j{};
    for (int k = 0; k < 4; ++k) {
      core::ArmAngles qp = r.angles, qm = r.angles;
      qp[kSolved[k]] += h;
      qm[kSolved[k]] -= h;
      const Vec4 fp = task(arm, hand, qp, w), fm = task(arm, hand, qm, w);
      for (int i = 0; i < 3; ++i) j[i][k] = (fp[i] - fm[i]) / (2.0 * h);
      j[3][k] = w * wrap_pi((fp[3] - fm[3]) / w) / (2.0 * h);
    }
    // Less damping near the goal: full Gauss–Newton steps converge quadratically once close.
    const double lambda = std::min(options.damping, std::sqrt(err2));
    const Vec4 dq = dls_step(j, e, lambda);
    for (int k = 0; k < 4; ++k) r.angles[kSolved[k]] += dq[k];
  }
  const core::ArmPose p = core::arm_forward_kinematics(arm, hand, r.angles);
  r.wrist_error_m = core::distance(p.wrist, wrist);
  r.swivel_error_rad = std::fabs(wrap_pi(swivel_angle(p, hand) - swivel_rad));
  return r;
}

}  // namespace graspd::drivers::sim
