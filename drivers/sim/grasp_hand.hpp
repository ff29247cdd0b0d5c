// The simulated hand: one closure parameter moves every glove sensor from the subject's flat-hand pose
// (closure 0) toward the fist (closure 1) in raw-count space; the grip aperture (thumb tip to index tip, from
// core's hand model) is tabulated against it so a wanted aperture can be turned back into a closure.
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

  // flat_raw + closure × (fist_raw − flat_raw); the flexion sensors of the middle, ring and little fingers close
  // further, by `wrap` of what is left toward the fist (they wrap round the object in a grasp; the thumb, the
  // index and every abduction sensor keep `closure`, so the grip aperture is unchanged).
  GloveRaw raw_at(double closure, double wrap = 0.0) const;
  core::Handshape handshape_at(double closure, double wrap = 0.0) const;  // raw_at through the calibration
  double aperture_at(double closure) const;           // thumb tip ↔ index tip, metres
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
