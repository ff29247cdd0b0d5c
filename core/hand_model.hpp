// Hand model: glove joint angles → 5 fingertips and 3 palm points (lab frame) and the convergence factor.
//
// Angles are in the 22-sensor wire order of docs/device-cyberglove.md "Sensor order" (HandSensor below). An 18-sensor
// glove lacks the four DIP sensors; expand_to_22() fills each DIP as dip_from_pip × PIP (default 2/3, the usual
// coupling of the distal to the proximal interphalangeal joint).
//
// Hand coordinates (metres, scaled by hand_m): x = radial (toward the thumb), y = palmar (out of the palm),
// z = distal (wrist → middle fingertip). The wrist joint is the origin. Positive flexion bends a joint toward the
// palm; the abduction sensors spread fingers apart (index radially from the middle finger, ring and pinkie
// ulnarly; the middle finger is the reference); thumb rotation swings the thumb toward the palm (opposition);
// thumb abduction opens it radially away from the index; palm arch cups the ring and pinkie metacarpals toward
// the palm; wrist pitch + = flexion toward the palm, wrist yaw + = radial deviation. The glove's wrist pitch and
// yaw rotate the whole hand about the wrist origin of the frame it is attached to (the forearm frame).
// Bone lengths are fractions of hand_m (after Buchholz et al. 1992), chosen so that the flat hand's middle
// fingertip lies exactly hand_m from the wrist; every fingertip stays within hand_m of the wrist in any pose.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/geometry.hpp"
#include "core/kinematics.hpp"
#include "core/result.hpp"
#include "core/subject.hpp"

namespace graspd::core {

// 22-sensor wire positions.
enum class HandSensor : std::size_t {
  thumb_rotation = 0, thumb_mcp, thumb_ip, thumb_abduction,
  index_mcp, index_pip, index_dip,
  middle_mcp, middle_pip, middle_dip, middle_index_abduction,
  ring_mcp, ring_pip, ring_dip, ring_middle_abduction,
  pinkie_mcp, pinkie_pip, pinkie_dip, pinkie_ring_abduction,
  palm_arch, wrist_pitch, wrist_yaw,
};

// A handshape: 22 joint angles in radians, 22-sensor order (the tag interchange's "hand").
using Handshape = std::array<double, kMaxGloveSensors>;

enum class Finger : std::size_t { thumb = 0, index, middle, ring, pinkie };
inline constexpr std::size_t kFingers = 5;
inline constexpr std::size_t kPalmPoints = 3;  // index knuckle (MCP), pinkie knuckle (MCP), palm base

struct HandKeypoints {
  std::array<Vec3, kFingers> fingertips;  // thumb, index, middle, ring, pinkie
  std::array<Vec3, kPalmPoints> palm;     // index MCP, pinkie MCP, palm base
};

struct HandModelOptions {
  double dip_from_pip = 2.0 / 3.0;  // 18-sensor gloves: DIP = dip_from_pip × PIP
};

// Angles from an 18- or 22-sensor glove (angles.size() is 18 or 22) to the 22-sensor order.
Handshape expand_to_22(std::span<const double> angles, const HandModelOptions& options = {});

// Keypoints in hand coordinates (see above), for a hand of length hand_m, including wrist pitch and yaw.
HandKeypoints hand_keypoints_local(const Handshape& shape, double hand_m);
// The same placed in the lab frame through `wrist` (normally ArmPose::forearm).
HandKeypoints hand_keypoints(const Handshape& shape, double hand_m, const WristFrame& wrist);

// d: mean distance from the fingertips to the centroid of the palm points (metres).
double mean_fingertip_spread(const HandKeypoints& k);

// A subject's hand: calibration, bone scale, and the flat/fist spreads that normalise the convergence factor.
class HandModel {
 public:
  // Fails (naming glove.flat_raw / glove.fist_raw) when the two poses give the same spread.
  static Result<HandModel> create(const Subject& subject, const HandModelOptions& options = {});

  // Raw glove values (glove.sensors of them, wire order) → 22 angles.
  Handshape handshape(std::span<const std::uint16_t> raw) const;
  Handshape handshape(std::span<const double> raw) const;
  // cf = (d − d_fist)/(d_flat − d_fist): 0 = fist, 1 = flat hand; not clamped (a pose beyond the calibration
  // poses reads slightly outside [0, 1]).
  double convergence_factor(const Handshape& shape) const;
  double convergence_factor(const HandKeypoints& keypoints) const;

  double hand_m() const { return hand_m_; }
  double d_flat_m() const { return d_flat_; }
  double d_fist_m() const { return d_fist_; }
  std::size_t sensors() const { return glove_.sensors; }

 private:
  GloveCalibration glove_;
  HandModelOptions options_;
  double hand_m_ = 0.19;
  double d_flat_ = 0.0;
  double d_fist_ = 0.0;
};

}  // namespace graspd::core
