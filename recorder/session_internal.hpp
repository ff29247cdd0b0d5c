// Pieces of the session recorder that do not need its state: clip headers, the plan as the manifest keeps it,
// device names. Internal to recorder/session*.cpp (and their tests).
#pragma once

#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "graspd/v1/clip.pb.h"
#include "recorder/session.hpp"
#include "recorder/session_manifest.hpp"

namespace graspd::recorder::session_detail {

// Everything the clip header says about one take.
v1::ClipHeader make_clip_header(const SessionPlan& plan, const std::string& session_id, const PlannedTrial& trial,
                                const std::string& clip_name, const SessionRecorderOptions& options,
                                core::Nanos start_ns);

// The plan as session.json keeps it, and back (the subject is parsed from its text; errors name the key).
ManifestPlan to_manifest_plan(const SessionPlan& plan);
core::Result<SessionPlan> plan_from_manifest(const SessionManifest& manifest);

// "cyberglove" | "gypsy" | "device".
std::string device_name(v1::ClipDevice device);

}  // namespace graspd::recorder::session_detail
