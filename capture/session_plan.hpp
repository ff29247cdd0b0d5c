// A guided session's plan from a SessionStart request: the one place that names a session without an id and checks
// a plan, for graspd's session requests and graspctl's `session start` alike.
#pragma once

#include <string>

#include "core/result.hpp"
#include "core/subject.hpp"
#include "graspd/v1/graspd.pb.h"
#include "recorder/session.hpp"

namespace graspd::capture {

// SUBJECT-OBJECT-<UTC yyyymmddThhmmssZ>: the id of a session started without one.
std::string default_session_id(const std::string& subject_id, const std::string& object);

// A session id that names one directory: not empty, not "." or "..", no '/' or NUL.
bool plain_name(const std::string& id);

// The plan of `start` for `subject` (whose file's text is subject_toml, "" when there is none): the object's name
// and box required (finite, edges > 0 m), its margin checked, session_id "" = default_session_id, else a plain
// name; angles, attempts and trigger speeds as given or the plan's defaults; then recorder::validate_plan. Errors
// name the request's field ("session_start.object_size: ...").
core::Result<recorder::SessionPlan> session_plan(const graspd::v1::SessionStart& start, const core::Subject& subject,
                                                 const std::string& subject_toml);

}  // namespace graspd::capture
