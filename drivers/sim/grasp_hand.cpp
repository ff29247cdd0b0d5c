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

namespace {
// Flexion sensors of the middle, ring and little fingers in wire order (cyberglove-protocol.md "Sensor order").
bool is_wrapping_finger(std::size_t sensor, std::size_t sensors) {
  if (sensors == 22) return (sensor >= 7 && sensor <= 9) || (sensor >= 11 && sensor <= 13) || (sensor >= 15 && sensor <= 17);
  return sensor == 6 || sensor == 7 || sensor == 9 || sensor == 10 || sensor == 12 || sensor == 13;
}
}  // namespace

GloveRaw GraspHand::raw_at(double closure, double wrap) const {
  GloveRaw raw{};
  for (std::size_t i = 0; i < glove_.sensors; ++i) {
    const double c = is_wrapping_finger(i, glove_.sensors) ? closure + wrap * (1.0 - closure) : closure;
    raw[i] = glove_.flat_raw[i] + c * (glove_.fist_raw[i] - glove_.flat_raw[i]);
  }
  return raw;
}

core::Handshape GraspHand::handshape_at(double closure, double wrap) const {
  const GloveRaw raw = raw_at(closure, wrap);
  return model_.handshape(std::span<const double>(raw.data(), glove_.sensors));
}

double GraspHand::aperture_at(double closure) const {
  const core::HandKeypoints k = core::hand_keypoints_local(handshape_at(closure), model_.hand_m());
  return core::distance(k.fingertips[0], k.fingertips[1]);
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
