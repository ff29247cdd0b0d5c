// Arm forward kinematics: exoskeleton raw channels → joint angles → shoulder, elbow, wrist and the wrist frame
// in the lab frame, plus the matcher's arm components (docs/tags-and-queries.md "Arm components").
//
// Lab frame (docs/subject-file.md): Z up, metres; the actor faces −Y, so +Y is behind the actor; +X is the actor's
// right. Null pose (all angles 0): standing, arm hanging straight down (−Z), palm facing the body's midline,
// thumb forward. For a RIGHT arm (conventions below; a left arm is the exact mirror image through the actor's
// sagittal plane, x → −x, so every angle means the same anatomical motion on either side):
//   shoulder flexion    +: the arm swings forward and up (90° = straight arm pointing forward, −Y)
//   shoulder abduction  +: the arm swings out to the side (90° = pointing right, +X)
//   shoulder rotation   +: internal rotation about the upper arm's long axis (a 90°-bent forearm swings toward
//                          the belly, −X)
//   elbow flexion       0 = straight arm, +: bends (90° in the null pose = forearm forward, −Y)
//   forearm pronation   +: pronation about the forearm's long axis (from the null pose the palm turns to face
//                          backward, +Y, and the thumb turns toward the body)
//   wrist flexion       +: the hand bends toward the palm
//   wrist deviation     +: radial deviation, toward the thumb
// Composition (intrinsic, proximal first): upper arm R_u = Rx(−flexion)·Ry(−abduction)·Rz(−rotation);
// forearm R_f = R_u·Rx(−elbow)·Rz(−pronation); hand R_h = R_f·Ry(+wrist flexion)·Rx(−wrist deviation).
// Each segment lies along its own local −Z. The Gypsy SDK's own Euler order (Z, X, Y) is not used: the channels
// here are raw potentiometer axes, one per anatomical motion.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "core/geometry.hpp"
#include "core/rotation.hpp"
#include "core/subject.hpp"

namespace graspd::core {

// Joint angles in radians, indexed by ArmAxis.
struct ArmAngles {
  std::array<double, kArmAxes> rad{};
  double operator[](ArmAxis a) const { return rad[static_cast<std::size_t>(a)]; }
  double& operator[](ArmAxis a) { return rad[static_cast<std::size_t>(a)]; }
};

// A frame at the wrist that the hand model attaches to. Axes are unit vectors in the lab frame:
//   distal = from the wrist toward the middle fingertip of a flat hand,
//   palmar = out of the palm, radial = toward the thumb side.
// For a right hand (radial, palmar, distal) is right-handed; for a left hand it is the mirror image
// (left-handed), so that hand-model coordinates mean the same anatomy for either hand.
// Null pose, right hand: distal = −Z, palmar = −X, radial = −Y.
struct WristFrame {
  Vec3 origin;  // wrist joint centre, lab frame, metres
  Vec3 radial{0, -1, 0};
  Vec3 palmar{-1, 0, 0};
  Vec3 distal{0, 0, -1};

  // Lab position of a point given in hand coordinates (radial, palmar, distal), metres.
  Vec3 to_lab(const Vec3& hand) const { return origin + radial * hand.x + palmar * hand.y + distal * hand.z; }
};

struct ArmPose {
  Vec3 shoulder;      // lab frame, metres
  Vec3 elbow;
  Vec3 wrist;
  WristFrame forearm;  // at the wrist, after pronation, before wrist flexion/deviation
  WristFrame hand;     // after the exoskeleton's wrist flexion and deviation
};

// deg = gain × (raw − offset) per channel (docs/subject-file.md), mapped through the channel map, then to radians.
// raw.size() must exceed every mapped channel (validate_subject guarantees channel < exo.channels()).
ArmAngles arm_angles(const ExoCalibration& exo, std::span<const std::uint16_t> raw);

// Forward kinematics for the given arm; segment lengths and the shoulder position from `arm`.
ArmPose arm_forward_kinematics(const ArmGeometry& arm, Hand hand, const ArmAngles& angles);

// The matcher's arm components at one frame, each scaled to unit length (a zero vector stays zero):
// velocity = wrist_next − wrist; forearm = wrist − elbow; pole = (e − s) − ((e − s)·u)u, u = unit(w − s).
struct ArmComponents {
  Vec3 velocity;
  Vec3 pole;
  Vec3 forearm;
};
ArmComponents arm_components(const Vec3& shoulder, const Vec3& elbow, const Vec3& wrist, const Vec3& wrist_next);
// The un-normalised pole vector (its length says how well defined the pole direction is).
Vec3 elbow_pole(const Vec3& shoulder, const Vec3& elbow, const Vec3& wrist);

}  // namespace graspd::core
