// The hand's context against the object, as the blend method compares it (TagContext in matcher/tag.hpp): the same
// definitions for tags (from two recorded frames) and for live queries (from the previous and the current frame).
#pragma once

#include "core/geometry.hpp"
#include "core/time.hpp"
#include "matcher/tag.hpp"
#include "matcher/zones.hpp"

namespace graspd::matcher {

// The object's smallest edge (its plain box, without the grasp margin), metres.
double object_size(const ObjectBox& box);

// Euclidean distance from p to the box grown by its margin (0 on or inside it), metres.
double grown_box_distance(const core::Vec3& p, const ObjectBox& box);

// The context at a frame whose effector is `now`, with `other` the effector `dt_ns` away (dt_ns > 0: the next
// frame, for tags; dt_ns < 0: the previous one, live). approach = (distance(later) − distance(earlier)) / |dt|,
// 0 when dt_ns is 0.
TagContext context_between(const core::Vec3& now, const core::Vec3& other, core::Nanos dt_ns, const ObjectBox& box);

}  // namespace graspd::matcher
