// JSON-lines interchange (docs/tags-and-queries.md): tags, match queries and match answers.
// Parse errors name the source, the line and the field, e.g. `tags.jsonl line 3: field "arm.pole": ...`.
#pragma once

#include <cstddef>
#include <functional>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/tag.hpp"

namespace graspd::matcher {

// One tag line: {"clip":…,"frame":…,"arm":{"velocity":[…],"pole":[…],"forearm":[…]},"cf":…,"hand":[…]}
// plus the optional "keypoints":[[x,y,z] × 8] (metres) and the optional
// "context":{"distance":m,"approach":m/s,"object_size":m} (TagContext; the blend method needs it). Unknown keys are
// ignored.
core::Result<Tag> parse_tag_line(std::string_view line);
std::string format_tag_line(const Tag& t);

// Reads every non-blank line of `in` as a tag; `source` names the input in errors.
core::Result<std::vector<Tag>> read_tags(std::istream& in, const std::string& source);
core::Result<std::vector<Tag>> read_tags_file(const std::string& path);
void write_tags(std::ostream& out, const std::vector<Tag>& tags);

// {"arm":{…},"effector":[x,y,z],"object":{"center":[x,y,z],"size":[dx,dy,dz],"margin":m}}; "margin" (metres,
// >= 0, default 0) is optional: the zones use the box grown by it on every side. Written only when not 0.
core::Result<MatchQuery> parse_query_line(std::string_view line);
std::string format_query_line(const MatchQuery& q);

// The answer line of one query: {"clip":…,"frame":…,"distance":…,"zone":…,"fallback":…}
struct AnswerLine {
  std::string clip;
  std::int64_t frame = 0;
  double distance = 0.0;
  Zone zone = Zone::far;
  bool fallback = false;
};
AnswerLine answer_line(const MoveTree& tree, const MatchAnswer& a);
std::string format_answer_line(const AnswerLine& a);
core::Result<AnswerLine> parse_answer_line(std::string_view line);

// Prefixes an error with "SOURCE line N: ".
core::Error at_line(const std::string& source, std::size_t line, const core::Error& e);

}  // namespace graspd::matcher
