// Zone classification (docs/tags-and-queries.md "The answer").
#include "matcher/zones.hpp"

#include <cmath>

namespace graspd::matcher {

std::string_view zone_name(Zone z) {
  switch (z) {
    case Zone::far: return "far";
    case Zone::near: return "near";
    case Zone::inside: return "inside";
  }
  return "far";
}

std::optional<Zone> zone_from_name(std::string_view name) {
  if (name == "far") return Zone::far;
  if (name == "near") return Zone::near;
  if (name == "inside") return Zone::inside;
  return std::nullopt;
}

ObjectBox grown_box(const ObjectBox& box) {
  const double m2 = 2 * box.margin_m;
  return {box.center_m, box.size_m + core::Vec3{m2, m2, m2}, 0.0};
}

std::optional<std::string_view> margin_problem(double margin_m) {
  if (!std::isfinite(margin_m)) return "must be a finite number";
  if (margin_m < 0.0) return "must be >= 0 m";
  return std::nullopt;
}

bool within_box(const core::Vec3& e, const ObjectBox& box, double scale) {
  const core::Vec3& c = box.center_m;
  const core::Vec3 s = grown_box(box).size_m;  // margin 0: the plain box, exactly
  return std::abs(e.x - c.x) <= scale * s.x / 2 && std::abs(e.y - c.y) <= scale * s.y / 2 &&
         std::abs(e.z - c.z) <= scale * s.z / 2;
}

Zone classify_zone(const core::Vec3& effector_m, const ObjectBox& box, const ZoneParams& params) {
  if (within_box(effector_m, box, params.inside_scale)) return Zone::inside;
  if (within_box(effector_m, box, params.near_scale)) return Zone::near;
  return Zone::far;
}

}  // namespace graspd::matcher
