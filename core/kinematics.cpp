// Arm forward kinematics (conventions in kinematics.hpp).
#include "core/kinematics.hpp"

namespace graspd::core {
namespace {

constexpr Vec3 kDown{0, 0, -1};

// Mirror through the sagittal plane (x → −x): a right-arm result becomes the left arm's.
Vec3 mirror(const Vec3& v) { return {-v.x, v.y, v.z}; }

WristFrame frame_at(const Vec3& origin, const Mat3& r, bool left) {
  // Right hand, local axes: radial = −Y, palmar = −X, distal = −Z (the null pose).
  WristFrame f;
  f.origin = origin;
  f.radial = r * Vec3{0, -1, 0};
  f.palmar = r * Vec3{-1, 0, 0};
  f.distal = r * Vec3{0, 0, -1};
  if (left) {
    f.radial = mirror(f.radial);
    f.palmar = mirror(f.palmar);
    f.distal = mirror(f.distal);
  }
  return f;
}

}  // namespace

ArmAngles arm_angles(const ExoCalibration& exo, std::span<const std::uint16_t> raw) {
  ArmAngles a;
  for (std::size_t i = 0; i < kArmAxes; ++i) a.rad[i] = deg_to_rad(exo_angle_deg(exo, static_cast<ArmAxis>(i), raw));
  return a;
}

ArmPose arm_forward_kinematics(const ArmGeometry& arm, Hand hand, const ArmAngles& q) {
  const Mat3 upper = rot_x(-q[ArmAxis::shoulder_flexion]) * rot_y(-q[ArmAxis::shoulder_abduction]) *
                     rot_z(-q[ArmAxis::shoulder_rotation]);
  const Mat3 fore = upper * rot_x(-q[ArmAxis::elbow_flexion]) * rot_z(-q[ArmAxis::forearm_pronation]);
  const Mat3 palm = fore * rot_y(q[ArmAxis::wrist_flexion]) * rot_x(-q[ArmAxis::wrist_deviation]);

  Vec3 to_elbow = upper * kDown * arm.upper_arm_m;
  Vec3 to_wrist = to_elbow + fore * kDown * arm.forearm_m;
  const bool left = hand == Hand::left;
  if (left) {
    to_elbow = mirror(to_elbow);
    to_wrist = mirror(to_wrist);
  }
  ArmPose p;
  p.shoulder = arm.shoulder_m;
  p.elbow = arm.shoulder_m + to_elbow;
  p.wrist = arm.shoulder_m + to_wrist;
  p.forearm = frame_at(p.wrist, fore, left);
  p.hand = frame_at(p.wrist, palm, left);
  return p;
}

Vec3 elbow_pole(const Vec3& shoulder, const Vec3& elbow, const Vec3& wrist) {
  const Vec3 se = elbow - shoulder;
  const Vec3 u = unit_or_zero(wrist - shoulder);
  return se - u * dot(se, u);
}

ArmComponents arm_components(const Vec3& shoulder, const Vec3& elbow, const Vec3& wrist, const Vec3& wrist_next) {
  return {unit_or_zero(wrist_next - wrist), unit_or_zero(elbow_pole(shoulder, elbow, wrist)),
          unit_or_zero(wrist - elbow)};
}

}  // namespace graspd::core
