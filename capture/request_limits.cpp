// request_problem: the per-field caps of every request; fit_to_frame_cap: replies and events within the frame cap.
#include "capture/request_limits.hpp"

#include <fmt/format.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/reflection.h>

#include "protocol/framing.hpp"

namespace graspd::capture {

namespace v1 = graspd::v1;
namespace pb = google::protobuf;

std::size_t find_control_character(std::string_view text, std::string_view allowed) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      if (allowed.find(static_cast<char>(c)) == std::string_view::npos) return i;
    } else if (c == 0xc2 && i + 1 < text.size()) {  // U+0080..U+009F, the C1 controls
      const auto d = static_cast<unsigned char>(text[i + 1]);
      if (d >= 0x80 && d <= 0x9f) return i;
    }
  }
  return std::string_view::npos;
}

namespace {

// The offset of the first byte that does not start or continue a well-formed UTF-8 sequence (overlong forms,
// surrogates and code points past U+10FFFF included), or npos.
std::size_t utf8_error_at(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xbf;  // the allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xc2 && c <= 0xdf) {
      n = 1;
    } else if (c >= 0xe0 && c <= 0xef) {
      n = 2;
      if (c == 0xe0) lo = 0xa0;
      if (c == 0xed) hi = 0x9f;
    } else if (c >= 0xf0 && c <= 0xf4) {
      n = 3;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;
    } else {
      return i;
    }
    if (i + n >= text.size()) return i;  // the sequence is cut off
    for (std::size_t k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(text[i + k]);
      if (k == 1 ? (d < lo || d > hi) : (d < 0x80 || d > 0xbf)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

std::optional<std::string> over_cap(std::string_view field, std::string_view value, std::size_t cap) {
  if (value.size() <= cap) return std::nullopt;
  return fmt::format("{}: {} bytes, over the {}-byte cap", field, value.size(), cap);
}

std::optional<std::string> control_problem(std::string_view field, std::string_view value,
                                           std::string_view allowed = {}) {
  if (const std::size_t bad = utf8_error_at(value); bad != std::string_view::npos) {
    return fmt::format("{}: not UTF-8 at byte {} (0x{:02x})", field, bad, static_cast<unsigned char>(value[bad]));
  }
  const std::size_t at = find_control_character(value, allowed);
  if (at == std::string_view::npos) return std::nullopt;
  return fmt::format("{}: a control character (0x{:02x}) at byte {}; {}", field, static_cast<unsigned char>(value[at]),
                     at, value[at] == '\0' ? "NUL is never allowed" : "not allowed in this field");
}

// A name that becomes a directory or a file name's part: required or not, within the cap, no control character,
// no '/', not "." or "..".
std::optional<std::string> name_problem(std::string_view field, std::string_view value, std::size_t cap,
                                        bool required) {
  if (value.empty()) {
    if (required) return fmt::format("{}: required (at most {} bytes)", field, cap);
    return std::nullopt;
  }
  if (auto p = over_cap(field, value, cap)) return p;
  if (auto p = control_problem(field, value)) return p;
  if (value.find('/') != std::string_view::npos || value == "." || value == "..") {
    return fmt::format("{}: '{}' must be a plain name (no '/', not '.' or '..')", field, value);
  }
  return std::nullopt;
}

std::optional<std::string> path_problem(std::string_view field, std::string_view value) {
  if (auto p = over_cap(field, value, kMaxPathBytes)) return p;
  return control_problem(field, value);
}

}  // namespace

std::optional<std::string> request_problem(const v1::ClientMessage& request) {
  using C = v1::ClientMessage;
  switch (request.body_case()) {
    case C::kSubscribe:
      if (request.subscribe().streams_size() > kMaxSubscribeStreams) {
        return fmt::format("subscribe.streams: {} entries, over the cap of {}", request.subscribe().streams_size(),
                           kMaxSubscribeStreams);
      }
      return std::nullopt;
    case C::kAuthenticate: return over_cap("authenticate.token", request.authenticate().token(), kMaxTokenBytes);
    case C::kSetObject: return name_problem("set_object.name", request.set_object().name(), kMaxNameBytes, true);
    case C::kLoadTree: return path_problem("load_tree.path", request.load_tree().path());
    case C::kSessionStart: {
      const auto& s = request.session_start();
      if (auto p = path_problem("session_start.subject", s.subject())) return p;
      if (auto p = name_problem("session_start.object", s.object(), kMaxNameBytes, true)) return p;
      if (auto p = name_problem("session_start.session_id", s.session_id(), kMaxIdBytes, false)) return p;
      if (s.angles_deg_size() > kMaxSessionAngles) {
        return fmt::format("session_start.angles_deg: {} entries, over the cap of {}", s.angles_deg_size(),
                           kMaxSessionAngles);
      }
      const std::uint64_t angles = s.angles_deg_size() == 0 ? 4 : static_cast<std::uint64_t>(s.angles_deg_size());
      const std::uint64_t attempts = s.attempts() == 0 ? 10 : s.attempts();
      if (angles * attempts > kMaxSessionTrials) {
        return fmt::format("session_start.attempts: {} angles x {} attempts is {} trials, over the cap of {}", angles,
                           attempts, angles * attempts, kMaxSessionTrials);
      }
      return std::nullopt;
    }
    case C::kSessionResume:
      return name_problem("session_resume.session_id", request.session_resume().session_id(), kMaxIdBytes, false);
    case C::kSessionNote: {
      const auto& text = request.session_note().text();
      if (auto p = over_cap("session_note.text", text, kMaxNoteBytes)) return p;
      return control_problem("session_note.text", text, "\t\n");
    }
    default: return std::nullopt;
  }
}

namespace {

constexpr std::size_t kCutStringBytes = 1024;

std::size_t frame_size(const pb::Message& m) {
  const std::size_t body = m.ByteSizeLong();
  std::string prefix;
  protocol::append_varint(body, prefix);
  return prefix.size() + body;
}

// Cuts every string longer than kCutStringBytes in `m` and the messages below it.
void cut_long_strings(pb::Message& m) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING) {
      auto cut = [](std::string s) {
        if (s.size() <= kCutStringBytes) return s;
        std::size_t keep = kCutStringBytes;
        while (keep > 0 && (static_cast<unsigned char>(s[keep]) & 0xc0) == 0x80) --keep;  // not inside a character
        const std::size_t was = s.size();
        s.resize(keep);
        return s + fmt::format(" ...(cut from {} bytes)", was);
      };
      if (f->is_repeated()) {
        for (int k = 0; k < r->FieldSize(m, f); ++k) r->SetRepeatedString(&m, f, k, cut(r->GetRepeatedString(m, f, k)));
      } else {
        std::string scratch;
        const std::string& v = r->GetStringReference(m, f, &scratch);
        if (v.size() > kCutStringBytes) r->SetString(&m, f, cut(v));
      }
    } else if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (f->is_repeated()) {
        for (int k = 0; k < r->FieldSize(m, f); ++k) cut_long_strings(*r->MutableRepeatedMessage(&m, f, k));
      } else if (r->HasField(m, f)) {
        cut_long_strings(*r->MutableMessage(&m, f));
      }
    }
  }
}

}  // namespace

bool fit_to_frame_cap(v1::ServerMessage& message, std::size_t max_bytes) {
  if (frame_size(message) <= max_bytes) return true;
  const std::size_t was = frame_size(message);
  cut_long_strings(message);
  if (frame_size(message) <= max_bytes) return true;
  if (!message.has_reply()) return false;
  const std::uint64_t id = message.reply().request_id();
  message.Clear();
  auto* e = message.mutable_reply()->mutable_error();
  message.mutable_reply()->set_request_id(id);
  e->set_code(v1::ERROR_INTERNAL);
  e->set_message(fmt::format("the reply was {} bytes, over the {}-byte frame cap (server.max_message_bytes)", was,
                             max_bytes));
  return frame_size(message) <= max_bytes;
}

}  // namespace graspd::capture
