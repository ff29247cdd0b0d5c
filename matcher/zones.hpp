// Zones from the end effector and the object's box, and the convergence-factor band of each zone
// (paper §3.4, docs/tags-and-queries.md). Band edges are inclusive: a cf exactly on an edge is in the band.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string_view>

#include "core/geometry.hpp"

namespace graspd::matcher {

enum class Zone { far = 0, near = 1, inside = 2 };
inline constexpr int kZoneCount = 3;

std::string_view zone_name(Zone z);
std::optional<Zone> zone_from_name(std::string_view name);

// Object's axis-aligned bounding box, lab frame, metres, and its grasp margin: the zones are taken from the box
// grown by margin_m on every side (edges size_m + 2·margin_m), then scaled as ZoneParams says. 0 = the plain box.
struct ObjectBox {
  core::Vec3 center_m;
  core::Vec3 size_m;     // full edge lengths dx, dy, dz
  double margin_m = 0.0;  // grasp margin, >= 0 and finite (validated where a box is read)
};

// The box the zones use: edges size_m + 2·margin_m, margin 0.
ObjectBox grown_box(const ObjectBox& box);

// Why a margin cannot be used ("must be >= 0 m" / "must be a finite number"), or nullopt when it can.
std::optional<std::string_view> margin_problem(double margin_m);

struct ZoneParams {
  double inside_scale = 1.0;  // box scale that counts as inside
  double near_scale = 1.5;    // box scale (about its centre) that counts as near
  friend bool operator==(const ZoneParams&, const ZoneParams&) = default;
};

// The closed interval [lo, hi] of cf a zone selects; ±infinity for an open side.
struct CfBand {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  friend bool operator==(const CfBand&, const CfBand&) = default;
};

struct BandParams {
  CfBand far{0.5, std::numeric_limits<double>::infinity()};
  CfBand near{0.2, 0.5};
  CfBand inside{-std::numeric_limits<double>::infinity(), 0.1};
  const CfBand& of(Zone z) const { return z == Zone::far ? far : (z == Zone::near ? near : inside); }
  friend bool operator==(const BandParams&, const BandParams&) = default;
};

// Effector within the box (grown by its margin) scaled by `scale` about its centre: |e − c| ≤ scale·(size + 2·margin)/2
// on every axis.
bool within_box(const core::Vec3& effector_m, const ObjectBox& box, double scale);
Zone classify_zone(const core::Vec3& effector_m, const ObjectBox& box, const ZoneParams& params = {});

// How far cf lies outside the band: lo − cf below it, cf − hi above it, 0 inside (edges included).
inline double band_gap(double cf, const CfBand& band) {
  if (cf <= band.lo) return band.lo - cf;
  if (cf >= band.hi) return cf - band.hi;
  return 0.0;
}

}  // namespace graspd::matcher
