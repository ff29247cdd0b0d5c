// Simulated hand closure and grip aperture (see grasp_hand.hpp).
#include "drivers/sim/grasp_hand.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace graspd::drivers::sim {
namespace {
constexpr std::size_t kTableSize = 401;
}

core::Result<GraspHand> GraspHand::create(const core::Subject& subject) {
  auto model = core::HandModel::create(subject);
  if (!model) return core::make_error(model.error().message);
  GraspHand hand(subject.glove, *model);
  // Find where the aperture stops shrinking (fingers crossing the thumb beyond it), then tabulate up to there.
  double best_c = 1.0, best_a = hand.aperture_at(1.0);
  for (int i = 0; i <= 200; ++i) {
    const double c = i / 200.0, a = hand.aperture_at(c);
    if (a < best_a) best_a = a, best_c = c;
  }
  hand.closure_span_ = std::max(best_c, 0.05);
  hand.table_.resize(kTableSize);
  for (std::size_t i = 0; i < kTableSize; ++i) {
    hand.table_[i] = hand.aperture_at(hand.closure_span_ * static_cast<double>(i) / (kTableSize - 1));
    if (i > 0) hand.table_[i] = std::min(hand.table_[i], hand.table_[i - 1]);  // keep it monotonic
  }
  return hand;
}

GloveRaw GraspHand::raw_at(double closure) const {
  GloveRaw raw{};
  for (std::size_t i = 0; i < glove_.sensors; ++i) {
    raw[i] = glove_.flat_raw[i] + closure * (glove_.fist_raw[i] - glove_.flat_raw[i]);
  }
  return raw;
}

core::Handshape GraspHand::handshape_at(double closure) const {
  const GloveRaw raw = raw_at(closure);
  return model_.handshape(std::span<const double>(raw.data(), glove_.sensors));
}

double GraspHand::aperture_at(double closure) const {
  const core::HandKeypoints k = core::hand_keypoints_local(handshape_at(closure), model_.hand_m());
  return core::distance(k.fingertips[0], k.fingertips[1]);
}

double GraspHand::power_closure(double depth_m, double from_closure) const {
  const double tissue_m = kTissue * model_.hand_m(), radius_m = 0.5 * std::max(depth_m, 0.0);
  auto gap_m = [&](double closure) {  // mean fingertip distance beyond the object's surface (< 0: inside it)
    const core::HandKeypoints k = core::hand_keypoints_local(handshape_at(closure), model_.hand_m());
    // Axis along x, on the palm side (y > 0) of the palm, level with the index and little-finger knuckles.
    const double axis_y = tissue_m + radius_m, axis_z = 0.5 * (k.palm[0].z + k.palm[1].z);
    double sum = 0.0;
    for (std::size_t f = 1; f < core::kFingers; ++f) {
      sum += std::hypot(k.fingertips[f].y - axis_y, k.fingertips[f].z - axis_z) - radius_m - tissue_m;
    }
    return sum / static_cast<double>(core::kFingers - 1);
  };
  const double c0 = std::clamp(from_closure, 0.0, 1.0);
  constexpr int kSteps = 200;
  if (gap_m(c0) <= 0.0) return c0;
  double prev = c0;
  for (int i = 1; i <= kSteps; ++i) {  // the first closure at which the fingers touch, refined by bisection
    const double c = c0 + (1.0 - c0) * i / kSteps;
    if (gap_m(c) > 0.0) { prev = c; continue; }
    double lo = prev, hi = c;
    for (int j = 0; j < 30; ++j) {
      const double mid = 0.5 * (lo + hi);
      (gap_m(mid) > 0.0 ? lo : hi) = mid;
    }
    return hi;
  }
  return 1.0;
}

double GraspHand::closure_for_aperture(double aperture_m) const {
  if (aperture_m >= table_.front()) return 0.0;
  if (aperture_m <= table_.back()) return closure_span_;
  // table_ decreases: find the first entry at or below the wanted aperture and interpolate.
  const auto it = std::lower_bound(table_.begin(), table_.end(), aperture_m, std::greater<double>());
  const auto i = static_cast<std::size_t>(it - table_.begin());
  const double a0 = table_[i - 1], a1 = table_[i];
  const double f = a0 > a1 ? (a0 - aperture_m) / (a0 - a1) : 0.0;
  return closure_span_ * (static_cast<double>(i - 1) + f) / (kTableSize - 1);
}

std::vector<std::uint16_t> glove_counts(const GloveRaw& raw, std::size_t sensors) {
  std::vector<std::uint16_t> out(sensors);
  for (std::size_t i = 0; i < sensors; ++i) {
    out[i] = static_cast<std::uint16_t>(std::clamp(std::lround(raw[i]), 1L, 255L));
  }
  return out;
}

}  // namespace graspd::drivers::sim
