// The object a clip header records, as the matcher's box (zones, distance-only, the blend method's context).
#pragma once

#include <string>

#include "core/result.hpp"
#include "graspd/v1/clip.pb.h"
#include "matcher/zones.hpp"

namespace graspd::recorder {

// Errors name `source` and the header field: a centre or size without 3 values, a margin that is negative or not
// finite. A clip written before margins existed has none: 0.
core::Result<matcher::ObjectBox> clip_object(const graspd::v1::ClipHeader& h, const std::string& source);

}  // namespace graspd::recorder
