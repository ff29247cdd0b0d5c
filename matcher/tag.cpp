// Arm components and the arm feature (docs/tags-and-queries.md "Arm components").
#include "matcher/tag.hpp"

#include <cmath>

namespace graspd::matcher {

core::Vec3 pole_vector(const ArmPositions& p) {
  const core::Vec3 upper = p.elbow_m - p.shoulder_m;
  const core::Vec3 u = core::unit_or_zero(p.wrist_m - p.shoulder_m);
  return upper - u * core::dot(upper, u);
}

ArmComponents arm_components(const ArmPositions& now, const ArmPositions& next) {
  return {next.wrist_m - now.wrist_m, pole_vector(now), now.wrist_m - now.elbow_m};
}

ArmComponents arm_components_live(const ArmPositions& previous, const ArmPositions& now) {
  return {now.wrist_m - previous.wrist_m, pole_vector(now), now.wrist_m - now.elbow_m};
}

namespace {
void put(ArmFeature& f, int at, const core::Vec3& v, double weight) {
  // Divides by the norm (rather than multiplying by its reciprocal) to match the reference definition bit for bit.
  const double n = core::norm(v);
  if (!(n > 0.0)) return;  // a zero vector stays zero
  const double k = std::sqrt(weight);
  f[at] = v.x / n * k;
  f[at + 1] = v.y / n * k;
  f[at + 2] = v.z / n * k;
}
}  // namespace

ArmFeature arm_feature(const ArmComponents& arm, const FeatureWeights& weights) {
  ArmFeature f{};
  put(f, 0, arm.velocity, weights.velocity);
  put(f, 3, arm.pole, weights.pole);
  put(f, 6, arm.forearm, weights.forearm);
  return f;
}

double feature_distance(const ArmFeature& a, const ArmFeature& b) {
  return std::sqrt(feature_distance_sq(a.data(), b.data()));
}

}  // namespace graspd::matcher
