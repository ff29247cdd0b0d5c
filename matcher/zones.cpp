// Zone classification (DESIGN.md "The matcher, exactly").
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

bool within_box(const core::Vec3& e, const ObjectBox& box, double scale) {
  const core::Vec3& c = box.center_m;
  const core::Vec3& s = box.size_m;
  return std::abs(e.x - c.x) <= scale * s.x / 2 && std::abs(e.y - c.y) <= scale * s.y / 2 &&
         std::abs(e.z - c.z) <= scale * s.z / 2;
}

Zone classify_zone(const core::Vec3& effector_m, const ObjectBox& box, const ZoneParams& params) {
  if (within_box(effector_m, box, params.inside_scale)) return Zone::inside;
  if (within_box(effector_m, box, params.near_scale)) return Zone::near;
  return Zone::far;
}

}  // namespace graspd::matcher
