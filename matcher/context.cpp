// The hand's context against the object.
#include "matcher/context.hpp"

#include <algorithm>
#include <cmath>

#include "matcher/baseline.hpp"

namespace graspd::matcher {

double object_size(const ObjectBox& box) { return std::min({box.size_m.x, box.size_m.y, box.size_m.z}); }

double grown_box_distance(const core::Vec3& p, const ObjectBox& box) { return box_distance(p, grown_box(box)); }

TagContext context_between(const core::Vec3& now, const core::Vec3& other, core::Nanos dt_ns, const ObjectBox& box) {
  TagContext c;
  c.distance_m = grown_box_distance(now, box);
  c.object_size_m = object_size(box);
  if (dt_ns != 0) {
    const double d_other = grown_box_distance(other, box);
    const double later_minus_earlier = dt_ns > 0 ? d_other - c.distance_m : c.distance_m - d_other;
    c.approach_mps = later_minus_earlier / (std::abs(static_cast<double>(dt_ns)) * 1e-9);
  }
  return c;
}

}  // namespace graspd::matcher
