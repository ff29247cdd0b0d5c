// JSON-lines interchange of tags, queries and answers (nlohmann-json), with errors that name line and field.
#include "matcher/tag_io.hpp"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

namespace graspd::matcher {

using json = nlohmann::ordered_json;  // keeps the key order of docs/tags-and-queries.md in output

namespace {

struct FieldError {
  std::string field;
  std::string what;
};

const json& need(const json& obj, const char* key, const std::string& path) {
  if (!obj.is_object()) throw FieldError{path.empty() ? key : path, "expected an object"};
  auto it = obj.find(key);
  if (it == obj.end()) throw FieldError{path.empty() ? key : path + "." + key, "missing"};
  return *it;
}

std::string join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

double number(const json& v, const std::string& field) {
  if (!v.is_number()) throw FieldError{field, "expected a number"};
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw FieldError{field, "not a finite number"};
  return d;
}

core::Vec3 vec3(const json& v, const std::string& field) {
  if (!v.is_array() || v.size() != 3) throw FieldError{field, "expected an array of 3 numbers"};
  return {number(v[0], field + "[0]"), number(v[1], field + "[1]"), number(v[2], field + "[2]")};
}

ArmComponents arm(const json& obj, const std::string& path) {
  const json& a = need(obj, "arm", path);
  const std::string p = join(path, "arm");
  return {vec3(need(a, "velocity", p), p + ".velocity"), vec3(need(a, "pole", p), p + ".pole"),
          vec3(need(a, "forearm", p), p + ".forearm")};
}

json vec_json(const core::Vec3& v) { return json::array({v.x, v.y, v.z}); }

json arm_json(const ArmComponents& a) {
  return {{"velocity", vec_json(a.velocity)}, {"pole", vec_json(a.pole)}, {"forearm", vec_json(a.forearm)}};
}

template <class F>
auto guarded(std::string_view line, F&& f) -> core::Result<decltype(f(std::declval<const json&>()))> {
  json j;
  try {
    j = json::parse(line);
  } catch (const json::parse_error& e) {
    return core::make_error("not JSON (byte " + std::to_string(e.byte) + ")");
  } catch (const json::exception& e) {  // e.g. a number that overflows a double: out_of_range.406
    return core::make_error(std::string("not usable JSON: ") + e.what());
  }
  if (!j.is_object()) return core::make_error("expected a JSON object");
  try {
    return f(j);
  } catch (const FieldError& e) {
    return core::make_error("field \"" + e.field + "\": " + e.what);
  } catch (const json::exception& e) {
    return core::make_error(std::string("bad value: ") + e.what());
  }
}

Tag tag_from(const json& j) {
  Tag t;
  const json& clip = need(j, "clip", "");
  if (!clip.is_string() || clip.get_ref<const std::string&>().empty()) throw FieldError{"clip", "expected a non-empty string"};
  t.clip = clip.get<std::string>();
  const json& frame = need(j, "frame", "");
  if (!frame.is_number_integer()) throw FieldError{"frame", "expected an integer"};
  t.frame = frame.get<std::int64_t>();
  t.arm = arm(j, "");
  t.cf = number(need(j, "cf", ""), "cf");
  const json& hand = need(j, "hand", "");
  if (!hand.is_array() || hand.empty()) throw FieldError{"hand", "expected an array of joint angles (radians)"};
  for (std::size_t i = 0; i < hand.size(); ++i) t.hand.angles_rad.push_back(number(hand[i], "hand[" + std::to_string(i) + "]"));
  if (auto it = j.find("keypoints"); it != j.end() && !it->is_null()) {
    if (!it->is_array() || it->size() != kKeypoints) throw FieldError{"keypoints", "expected 8 points [x,y,z]"};
    std::array<core::Vec3, kKeypoints> k;
    for (int i = 0; i < kKeypoints; ++i) k[i] = vec3((*it)[i], "keypoints[" + std::to_string(i) + "]");
    t.hand.keypoints_m = k;
  }
  if (auto it = j.find("context"); it != j.end() && !it->is_null()) {
    if (!it->is_object()) throw FieldError{"context", "expected {\"distance\":m,\"approach\":m/s,\"object_size\":m}"};
    TagContext c;
    c.distance_m = number(need(*it, "distance", "context"), "context.distance");
    c.approach_mps = number(need(*it, "approach", "context"), "context.approach");
    c.object_size_m = number(need(*it, "object_size", "context"), "context.object_size");
    if (!(c.distance_m >= 0.0)) throw FieldError{"context.distance", "expected metres >= 0"};
    if (!(c.object_size_m >= 0.0)) throw FieldError{"context.object_size", "expected metres >= 0"};
    t.context = c;
  }
  return t;
}

}  // namespace

core::Error at_line(const std::string& source, std::size_t line, const core::Error& e) {
  return core::make_error(source + " line " + std::to_string(line) + ": " + e.message, e.code);
}

core::Result<Tag> parse_tag_line(std::string_view line) { return guarded(line, tag_from); }

std::string format_tag_line(const Tag& t) {
  json j = {{"clip", t.clip}, {"frame", t.frame}, {"arm", arm_json(t.arm)}, {"cf", t.cf}, {"hand", t.hand.angles_rad}};
  if (t.hand.keypoints_m) {
    json k = json::array();
    for (const core::Vec3& p : *t.hand.keypoints_m) k.push_back(vec_json(p));
    j["keypoints"] = k;
  }
  if (t.context) {
    j["context"] = {{"distance", t.context->distance_m}, {"approach", t.context->approach_mps},
                    {"object_size", t.context->object_size_m}};
  }
  return j.dump();
}

core::Result<std::vector<Tag>> read_tags(std::istream& in, const std::string& source) {
  std::vector<Tag> tags;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto t = parse_tag_line(line);
    if (!t) return at_line(source, n, t.error());
    tags.push_back(std::move(t.value()));
  }
  if (in.bad()) return core::make_error(source + ": read error");
  return tags;
}

core::Result<std::vector<Tag>> read_tags_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open for reading");
  return read_tags(in, path);
}

void write_tags(std::ostream& out, const std::vector<Tag>& tags) {
  for (const Tag& t : tags) out << format_tag_line(t) << '\n';
}

core::Result<MatchQuery> parse_query_line(std::string_view line) {
  return guarded(line, [](const json& j) {
    MatchQuery q;
    q.arm = arm(j, "");
    q.effector_m = vec3(need(j, "effector", ""), "effector");
    const json& o = need(j, "object", "");
    q.object.center_m = vec3(need(o, "center", "object"), "object.center");
    q.object.size_m = vec3(need(o, "size", "object"), "object.size");
    if (q.object.size_m.x < 0 || q.object.size_m.y < 0 || q.object.size_m.z < 0) {
      throw FieldError{"object.size", "sizes must be >= 0"};
    }
    if (auto it = o.find("margin"); it != o.end()) {
      if (!it->is_number()) throw FieldError{"object.margin", "expected a number (metres)"};
      q.object.margin_m = it->get<double>();
      if (auto why = margin_problem(q.object.margin_m)) throw FieldError{"object.margin", std::string(*why)};
    }
    return q;
  });
}

std::string format_query_line(const MatchQuery& q) {
  json object = {{"center", vec_json(q.object.center_m)}, {"size", vec_json(q.object.size_m)}};
  if (q.object.margin_m != 0.0) object["margin"] = q.object.margin_m;
  json j = {{"arm", arm_json(q.arm)}, {"effector", vec_json(q.effector_m)}, {"object", object}};
  return j.dump();
}

AnswerLine answer_line(const MoveTree& tree, const MatchAnswer& a) {
  return {std::string(tree.clip(a.tag)), tree.frame(a.tag), a.distance, a.zone, a.fallback};
}

std::string format_answer_line(const AnswerLine& a) {
  json j = {{"clip", a.clip}, {"frame", a.frame}, {"distance", a.distance}, {"zone", zone_name(a.zone)},
            {"fallback", a.fallback}};
  return j.dump();
}

core::Result<AnswerLine> parse_answer_line(std::string_view line) {
  return guarded(line, [](const json& j) {
    AnswerLine a;
    const json& clip = need(j, "clip", "");
    if (!clip.is_string()) throw FieldError{"clip", "expected a string"};
    a.clip = clip.get<std::string>();
    const json& frame = need(j, "frame", "");
    if (!frame.is_number_integer()) throw FieldError{"frame", "expected an integer"};
    a.frame = frame.get<std::int64_t>();
    a.distance = number(need(j, "distance", ""), "distance");
    const json& zone = need(j, "zone", "");
    auto z = zone.is_string() ? zone_from_name(zone.get<std::string>()) : std::nullopt;
    if (!z) throw FieldError{"zone", "expected \"far\", \"near\" or \"inside\""};
    a.zone = *z;
    const json& fb = need(j, "fallback", "");
    if (!fb.is_boolean()) throw FieldError{"fallback", "expected true or false"};
    a.fallback = fb.get<bool>();
    return a;
  });
}

}  // namespace graspd::matcher
