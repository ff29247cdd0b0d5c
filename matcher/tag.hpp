// Tags of the move tree (paper §3.2–3.3, docs/tags-and-queries.md): arm components, the 9-D arm
// feature they are compared by, the handshape and convergence factor a tag carries.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"

namespace graspd::matcher {

inline constexpr int kFeatureDims = 9;
inline constexpr int kKeypoints = 8;  // 5 fingertips (thumb → little), then 3 palm points

// The paper's three arm components, lab frame, metres (per frame for velocity).
struct ArmComponents {
  core::Vec3 velocity;  // w(i+1) − w(i): direction the wrist moves
  core::Vec3 pole;      // elbow's offset from the shoulder–wrist line
  core::Vec3 forearm;   // w − e
  friend bool operator==(const ArmComponents&, const ArmComponents&) = default;
};

// Lab-frame joint centres of one frame (metres).
struct ArmPositions {
  core::Vec3 shoulder_m;
  core::Vec3 elbow_m;
  core::Vec3 wrist_m;
};

// Per-component weights of the arm distance: d² = Σ_k w_k ‖unit(a_k) − unit(b_k)‖². Default 1 each.
struct FeatureWeights {
  double velocity = 1.0;
  double pole = 1.0;
  double forearm = 1.0;
  friend bool operator==(const FeatureWeights&, const FeatureWeights&) = default;
};

// The 9-vector the KD-tree indexes: each component scaled to unit length (zero stays zero), then by √w_k.
using ArmFeature = std::array<double, kFeatureDims>;

// Glove joint angles (radians, in the glove's sensor order: 22 or 18 of them) and, when known, the hand
// keypoints in the lab frame (metres).
struct Handshape {
  std::vector<double> angles_rad;
  std::optional<std::array<core::Vec3, kKeypoints>> keypoints_m;
  friend bool operator==(const Handshape&, const Handshape&) = default;
};

// Where the hand was against the object at a tag's frame: what the blend method compares beside the arm feature
// (matcher/context.hpp says how each is taken, live and offline alike).
struct TagContext {
  double distance_m = 0.0;     // effector (wrist) to the object's box grown by its margin; 0 on or inside it
  double approach_mps = 0.0;   // d(distance)/dt: negative while the hand closes in, positive while it leaves
  double object_size_m = 0.0;  // the object's smallest edge (its plain box): what the grip closes around
  friend bool operator==(const TagContext&, const TagContext&) = default;
};

struct Tag {
  std::string clip;     // clip id, e.g. "S01-a30-t04"
  std::int64_t frame = 0;
  ArmComponents arm;
  double cf = 0.0;      // convergence factor: 0 = fist, 1 = flat hand
  Handshape hand;
  std::optional<TagContext> context = std::nullopt;  // known when the tag came from a clip with its object and times
  friend bool operator==(const Tag&, const Tag&) = default;
};

// Pole vector: (e − s) − ((e − s)·u)u with u = unit(w − s).
core::Vec3 pole_vector(const ArmPositions& p);

// Components at frame i from the positions at i and i+1 (velocity = w(i+1) − w(i)).
ArmComponents arm_components(const ArmPositions& now, const ArmPositions& next);

// Components when only the past is known (live use): velocity = w(i) − w(i−1).
ArmComponents arm_components_live(const ArmPositions& previous, const ArmPositions& now);

ArmFeature arm_feature(const ArmComponents& arm, const FeatureWeights& weights = {});

// Euclidean distance between features, summed in dimension order (the one definition every path uses).
inline double feature_distance_sq(const double* a, const double* b) {
  double sum = 0.0;
  for (int i = 0; i < kFeatureDims; ++i) {
    const double d = a[i] - b[i];
    sum += d * d;
  }
  return sum;
}
double feature_distance(const ArmFeature& a, const ArmFeature& b);

}  // namespace graspd::matcher
