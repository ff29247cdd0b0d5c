// Printing a clip replay report: text for people, one JSON object for scripts (`graspctl clip replay [--json]`).
#pragma once

#include <string>

#include "recorder/clip_replay.hpp"

namespace graspd::tools::clip_replay {

std::string report_text(const recorder::ClipReplay& r, const recorder::ReplayTolerance& tol, double seconds);
std::string report_json(const recorder::ClipReplay& r, const recorder::ReplayTolerance& tol, double seconds);

}  // namespace graspd::tools::clip_replay
