// Numerical inverse kinematics of the arm on the project's own forward kinematics (core/kinematics.hpp): damped
// least squares over shoulder flexion, abduction, rotation and elbow flexion for a wrist position, with the
// elbow's swivel about the shoulder–wrist axis as the fourth task (the arm's redundancy).
#pragma once

#include "core/geometry.hpp"
#include "core/kinematics.hpp"
#include "core/subject.hpp"

namespace graspd::drivers::sim {

// Swivel angle (rad) of the elbow about the shoulder→wrist axis u. 0: the elbow points the way of the reference
// direction (0, 0.5, −1) — down and back — projected perpendicular to u; positive turns the elbow outward (away
// from the body: +X for a right arm, −X for a left arm). Undefined (0) for a straight arm.
double swivel_angle(const core::ArmPose& pose, core::Hand hand);

struct IkOptions {
  int max_iterations = 60;
  double damping = 0.02;          // λ of the damped least squares (in task units: metres)
  double swivel_weight_m = 0.1;   // metres per radian of swivel error in the task vector
  double tolerance_m = 1e-7;      // stop when the weighted task error is below this
};

struct IkResult {
  core::ArmAngles angles;  // shoulder, elbow solved; pronation and wrist angles copied from the seed
  double wrist_error_m = 0.0;
  double swivel_error_rad = 0.0;
  int iterations = 0;
};

// Solves for the wrist at `wrist` (lab frame) with the given swivel, starting from `seed` (the previous solution
// along a path, so consecutive solutions stay on one branch).
IkResult solve_arm_ik(const core::ArmGeometry& arm, core::Hand hand, const core::Vec3& wrist, double swivel_rad,
                      const core::ArmAngles& seed, const IkOptions& options = {});

}  // namespace graspd::drivers::sim
