// The one way graspd opens a file that a request names (capture/request_files.hpp), under the daemon's namespace.
#pragma once

#include "capture/request_files.hpp"

namespace graspd::daemon {

using capture::kMaxSubjectFileBytes;
using capture::kMaxTreeFileBytes;
using capture::load_request_subject;
using capture::load_request_tree;
using capture::open_request_file;
using capture::read_request_file;
using capture::request_file_cap;
using capture::RequestFile;
using capture::RequestFileKind;
using capture::to_string;

}  // namespace graspd::daemon
