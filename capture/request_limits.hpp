// What graspd accepts in a request, checked before any work is done for it, by every interface that takes
// requests (the socket now; HTTP and a broker later call the same check): a cap per string field, no NUL or
// control characters in a field that becomes a file name, a path or a log line, names that make directories
// plain, bounded repeated fields. And the other direction: every reply and event is made to fit the frame cap,
// whatever was stored before.
//
// The caps (bytes, UTF-8):
//   set_object.name, session_start.object            128  required; a plain name (no '/', not "." or "..")
//   session_start.session_id, session_resume.session_id 128  "" = chosen by graspd; else a plain name
//   load_tree.path, session_start.subject           4095  no control characters (a path, or the subject's id)
//   session_note.text                               4096  tab and newline allowed, no other control character
//   authenticate.token                              1024
//   subscribe.streams                                 16 entries
//   session_start.angles_deg                          72 entries, and at most 5000 trials (angles x attempts)
// A refusal is ERROR_INVALID_ARGUMENT whose message names the field and the cap or the character.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "graspd/v1/graspd.pb.h"

namespace graspd::capture {

inline constexpr std::size_t kMaxNameBytes = 128;
inline constexpr std::size_t kMaxIdBytes = 128;
inline constexpr std::size_t kMaxPathBytes = 4095;
inline constexpr std::size_t kMaxNoteBytes = 4096;
inline constexpr std::size_t kMaxTokenBytes = 1024;
inline constexpr int kMaxSubscribeStreams = 16;
inline constexpr int kMaxSessionAngles = 72;
inline constexpr std::uint64_t kMaxSessionTrials = 5000;

// Why `request` is refused ("set_object.name: 1048576 bytes, over the 128-byte cap"), or nothing when every field
// is within its limits. Checks only the shape of the fields (nothing is opened or looked up).
std::optional<std::string> request_problem(const graspd::v1::ClientMessage& request);

// The first control character in `text` (C0, DEL, or C1 as UTF-8), other than those in `allowed`, as its byte
// offset; npos when there is none.
std::size_t find_control_character(std::string_view text, std::string_view allowed = {});

// Makes `message` fit in a frame of max_bytes (its length prefix included). Strings longer than 1024 bytes are cut
// at a UTF-8 boundary and marked " ...(cut from N bytes)"; if it is still too large, a Reply keeps its request_id
// and becomes ERROR_INTERNAL saying how large it was. Returns whether the message now fits (an event that does not
// is for the caller to drop).
bool fit_to_frame_cap(graspd::v1::ServerMessage& message, std::size_t max_bytes);

}  // namespace graspd::capture
