// libFuzzer target for matcher/tag_io.hpp's JSON-lines readers. Byte 0 picks the reader (mod 4): 0 = read_tags on
// the rest as a stream of lines, 1 = parse_tag_line, 2 = parse_query_line, 3 = parse_answer_line. Invariants
// (checked with __builtin_trap): no exception escapes; what parses formats to a line that parses back equal, and
// formatting that again gives the same line; errors are non-empty (read_tags' name the source and the line).
//
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "matcher/tag_io.hpp"

namespace mt = graspd::matcher;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

void tag_roundtrip(const mt::Tag& t) {
  require(!t.clip.empty() && std::isfinite(t.cf) && !t.hand.angles_rad.empty());
  const std::string line = mt::format_tag_line(t);
  require(line.find('\n') == std::string::npos);
  const auto back = mt::parse_tag_line(line);
  require(back.ok() && *back == t && mt::format_tag_line(*back) == line);
}

void fuzz_stream(std::string_view text) {
  std::istringstream in{std::string(text)};
  const auto tags = mt::read_tags(in, "fuzz.jsonl");
  if (!tags) {
    require(tags.error().message.rfind("fuzz.jsonl", 0) == 0);
    return;
  }
  for (const mt::Tag& t : *tags) tag_roundtrip(t);
  std::ostringstream out;
  mt::write_tags(out, *tags);
  std::istringstream again(out.str());
  const auto back = mt::read_tags(again, "again.jsonl");
  require(back.ok() && *back == *tags);
}

void fuzz_query(std::string_view line) {
  const auto q = mt::parse_query_line(line);
  if (!q) {
    require(!q.error().message.empty());
    return;
  }
  require(q->object.size_m.x >= 0 && q->object.size_m.y >= 0 && q->object.size_m.z >= 0);
  const std::string text = mt::format_query_line(*q);
  const auto back = mt::parse_query_line(text);
  require(back.ok() && back->arm == q->arm && back->effector_m == q->effector_m &&
          back->object.center_m == q->object.center_m && back->object.size_m == q->object.size_m);
  require(mt::format_query_line(*back) == text);
}

void fuzz_answer(std::string_view line) {
  const auto a = mt::parse_answer_line(line);
  if (!a) {
    require(!a.error().message.empty());
    return;
  }
  const std::string text = mt::format_answer_line(*a);
  const auto back = mt::parse_answer_line(text);
  require(back.ok() && back->clip == a->clip && back->frame == a->frame && back->distance == a->distance &&
          back->zone == a->zone && back->fallback == a->fallback);
  require(mt::format_answer_line(*back) == text);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 4) {
    case 0: fuzz_stream(text); break;
    case 1: {
      const auto t = mt::parse_tag_line(text);
      if (t) tag_roundtrip(*t);
      else require(!t.error().message.empty());
      break;
    }
    case 2: fuzz_query(text); break;
    default: fuzz_answer(text); break;
  }
  return 0;
}
