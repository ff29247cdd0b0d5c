// The simulated hand: one closure parameter moves every glove sensor from the subject's flat-hand pose
// (closure 0) toward the fist (closure 1) in raw-count space; the grip aperture (thumb tip to index tip, from
// core's hand model) is tabulated against it so a wanted aperture can be turned back into a closure, and the
// power grasp's closure (the fingers wrapped round an object held against the palm) is found from the object's
// size with the same hand model.
#pragma once

#include <array>
#include <vector>

#include "core/hand_model.hpp"
#include "core/result.hpp"
#include "core/subject.hpp"

namespace graspd::drivers::sim {

// Continuous raw glove values (before rounding), glove.sensors of them in wire order.
using GloveRaw = std::array<double, core::kMaxGloveSensors>;

class GraspHand {
 public:
  // Fails when the subject's hand model cannot be made (flat and fist give the same spread).
  static core::Result<GraspHand> create(const core::Subject& subject);

  // flat_raw + closure × (fist_raw − flat_raw), every sensor.
  GloveRaw raw_at(double closure) const;
  core::Handshape handshape_at(double closure) const;  // raw_at through the calibration
  double aperture_at(double closure) const;           // thumb tip ↔ index tip, metres
  // Power grasp of an object whose extent from the palm to its far side is depth_m: the object lies across the
  // palm (touching it, its axis radial, level with the knuckles) and the hand closes from `from_closure` until
  // the index…little fingertips (mean distance) reach its surface, or to the fist if they never do (an object
  // thinner than the channel a fist encloses). Soft tissue kTissue × hand length on palm and fingertips.
  double power_closure(double depth_m, double from_closure = 0.0) const;
  static constexpr double kTissue = 0.05;
  // The closure in [0, closure_of_min_aperture] whose aperture is `aperture_m` (clamped to what the hand can do).
  double closure_for_aperture(double aperture_m) const;
  double max_aperture_m() const { return table_.front(); }
  double min_aperture_m() const { return table_.back(); }
  const core::HandModel& model() const { return model_; }

 private:
  GraspHand(core::GloveCalibration glove, core::HandModel model) : glove_(std::move(glove)), model_(model) {}
  core::GloveCalibration glove_;
  core::HandModel model_;
  double closure_span_ = 1.0;   // closure of the smallest aperture: the table covers [0, span]
  std::vector<double> table_;   // aperture at closure span × i / (n − 1), decreasing
};

// Raw counts as the glove sends them: rounded and clamped to the 8-bit range 1..255.
std::vector<std::uint16_t> glove_counts(const GloveRaw& raw, std::size_t sensors);

}  // namespace graspd::drivers::sim
