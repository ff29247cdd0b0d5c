// Subject file: TOML parsing with toml++, validation that names the key, and a round-trip formatter.
#include "core/subject.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

namespace graspd::core {
namespace {

// Each reader returns false and fills `err` ("<file>: <key>: <what>").
struct Reader {
  std::string_view file;
  std::string err;

  bool fail(std::string_view key, const std::string& what) {
    err = std::string(file) + ": " + std::string(key) + ": " + what;
    return false;
  }

  const toml::table* table(const toml::table& root, std::string_view key) {
    const toml::node* n = root.get(key);
    if (n == nullptr) return fail(key, "missing table"), nullptr;
    if (!n->is_table()) return fail(key, "expected a table"), nullptr;
    return n->as_table();
  }

  bool number(const toml::table& t, std::string_view sect, std::string_view key, double& out) {
    const std::string k = std::string(sect) + "." + std::string(key);
    const toml::node* n = t.get(key);
    if (n == nullptr) return fail(k, "missing key");
    if (auto v = n->value_exact<double>()) {
      out = *v;
    } else if (auto i = n->value_exact<std::int64_t>()) {
      out = static_cast<double>(*i);
    } else {
      return fail(k, "expected a number");
    }
    if (!std::isfinite(out)) return fail(k, "expected a finite number");
    return true;
  }

  bool integer(const toml::table& t, std::string_view sect, std::string_view key, std::int64_t& out) {
    const std::string k = std::string(sect) + "." + std::string(key);
    const toml::node* n = t.get(key);
    if (n == nullptr) return fail(k, "missing key");
    auto v = n->value_exact<std::int64_t>();
    if (!v) return fail(k, "expected an integer");
    out = *v;
    return true;
  }

  bool string(const toml::table& t, std::string_view sect, std::string_view key, std::string& out) {
    const std::string k = std::string(sect) + "." + std::string(key);
    const toml::node* n = t.get(key);
    if (n == nullptr) return fail(k, "missing key");
    auto v = n->value_exact<std::string>();
    if (!v) return fail(k, "expected a string");
    out = *v;
    return true;
  }

  bool numbers(const toml::table& t, std::string_view sect, std::string_view key, std::vector<double>& out) {
    const std::string k = std::string(sect) + "." + std::string(key);
    const toml::node* n = t.get(key);
    if (n == nullptr) return fail(k, "missing key");
    const toml::array* a = n->as_array();
    if (a == nullptr) return fail(k, "expected an array of numbers");
    out.clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      double v = 0.0;
      if (auto d = e.value_exact<double>()) {
        v = *d;
      } else if (auto j = e.value_exact<std::int64_t>()) {
        v = static_cast<double>(*j);
      } else {
        return fail(k + "[" + std::to_string(i) + "]", "expected a number");
      }
      if (!std::isfinite(v)) return fail(k + "[" + std::to_string(i) + "]", "expected a finite number");
      out.push_back(v);
    }
    return true;
  }

  // Rejects keys the format does not define (catches typos such as "gain" for "gain_deg").
  bool only_keys(const toml::table& t, std::string_view sect, std::initializer_list<std::string_view> allowed) {
    for (const auto& [key, node] : t) {
      bool known = false;
      for (std::string_view a : allowed) known = known || key.str() == a;
      if (!known) {
        return fail(sect.empty() ? std::string(key.str()) : std::string(sect) + "." + std::string(key.str()),
                    "unknown key");
      }
    }
    return true;
  }
};

bool read_subject_table(Reader& r, const toml::table& root, Subject& s) {
  const toml::table* t = r.table(root, "subject");
  if (t == nullptr || !r.only_keys(*t, "subject", {"id", "hand"})) return false;
  std::string hand;
  if (!r.string(*t, "subject", "id", s.id) || !r.string(*t, "subject", "hand", hand)) return false;
  if (hand == "right") {
    s.hand = Hand::right;
  } else if (hand == "left") {
    s.hand = Hand::left;
  } else {
    return r.fail("subject.hand", "expected \"right\" or \"left\", got \"" + hand + "\"");
  }
  return true;
}

bool read_arm(Reader& r, const toml::table& root, Subject& s) {
  const toml::table* t = r.table(root, "arm");
  if (t == nullptr || !r.only_keys(*t, "arm", {"shoulder_m", "upper_arm_m", "forearm_m", "hand_m"})) return false;
  std::vector<double> sh;
  if (!r.numbers(*t, "arm", "shoulder_m", sh)) return false;
  if (sh.size() != 3) return r.fail("arm.shoulder_m", "expected 3 values [x, y, z], got " + std::to_string(sh.size()));
  s.arm.shoulder_m = {sh[0], sh[1], sh[2]};
  return r.number(*t, "arm", "upper_arm_m", s.arm.upper_arm_m) && r.number(*t, "arm", "forearm_m", s.arm.forearm_m) &&
         r.number(*t, "arm", "hand_m", s.arm.hand_m);
}

bool read_exo(Reader& r, const toml::table& root, Subject& s) {
  const toml::table* t = r.table(root, "exo");
  if (t == nullptr) return false;
  if (!r.only_keys(*t, "exo",
                   {kArmAxisKeys[0], kArmAxisKeys[1], kArmAxisKeys[2], kArmAxisKeys[3], kArmAxisKeys[4],
                    kArmAxisKeys[5], kArmAxisKeys[6], "offset", "gain_deg"})) {
    return false;
  }
  for (std::size_t a = 0; a < kArmAxes; ++a) {
    std::int64_t c = 0;
    if (!r.integer(*t, "exo", kArmAxisKeys[a], c)) return false;
    if (c < 0) return r.fail("exo." + std::string(kArmAxisKeys[a]), "channel must be >= 0");
    s.exo.channel[a] = static_cast<std::size_t>(c);
  }
  return r.numbers(*t, "exo", "offset", s.exo.offset) && r.numbers(*t, "exo", "gain_deg", s.exo.gain_deg);
}

bool read_glove(Reader& r, const toml::table& root, Subject& s) {
  const toml::table* t = r.table(root, "glove");
  if (t == nullptr || !r.only_keys(*t, "glove", {"sensors", "offset", "gain_rad", "flat_raw", "fist_raw"})) {
    return false;
  }
  std::int64_t n = 0;
  if (!r.integer(*t, "glove", "sensors", n)) return false;
  if (n != 18 && n != 22) return r.fail("glove.sensors", "expected 18 or 22, got " + std::to_string(n));
  s.glove.sensors = static_cast<std::size_t>(n);
  return r.numbers(*t, "glove", "offset", s.glove.offset) && r.numbers(*t, "glove", "gain_rad", s.glove.gain_rad) &&
         r.numbers(*t, "glove", "flat_raw", s.glove.flat_raw) && r.numbers(*t, "glove", "fist_raw", s.glove.fist_raw);
}

Error key_error(std::string_view name, std::string_view key, const std::string& what) {
  return make_error(std::string(name) + ": " + std::string(key) + ": " + what);
}

Status check_lengths(const Subject& s, std::string_view name) {
  const std::size_t ch = s.exo.offset.size();
  if (ch == 0 || ch > kMaxExoChannels) {
    return key_error(name, "exo.offset", "expected 1.." + std::to_string(kMaxExoChannels) + " values, got " +
                                             std::to_string(ch));
  }
  if (s.exo.gain_deg.size() != ch) {
    return key_error(name, "exo.gain_deg", "expected " + std::to_string(ch) + " values (one per exo.offset), got " +
                                               std::to_string(s.exo.gain_deg.size()));
  }
  for (std::size_t a = 0; a < kArmAxes; ++a) {
    const std::string key = "exo." + std::string(kArmAxisKeys[a]);
    if (s.exo.channel[a] >= ch) {
      return key_error(name, key, "channel " + std::to_string(s.exo.channel[a]) + " out of range (exo.offset has " +
                                      std::to_string(ch) + " channels)");
    }
    for (std::size_t b = 0; b < a; ++b) {
      if (s.exo.channel[b] == s.exo.channel[a]) {
        return key_error(name, key, "channel " + std::to_string(s.exo.channel[a]) + " already used by exo." +
                                        std::string(kArmAxisKeys[b]));
      }
    }
  }
  const std::size_t n = s.glove.sensors;
  if (n != 18 && n != 22) return key_error(name, "glove.sensors", "expected 18 or 22, got " + std::to_string(n));
  const std::pair<std::string_view, const std::vector<double>*> arrays[] = {
      {"glove.offset", &s.glove.offset},
      {"glove.gain_rad", &s.glove.gain_rad},
      {"glove.flat_raw", &s.glove.flat_raw},
      {"glove.fist_raw", &s.glove.fist_raw}};
  for (const auto& [key, v] : arrays) {
    if (v->size() != n) {
      return key_error(name, key, "expected " + std::to_string(n) + " values (glove.sensors), got " +
                                      std::to_string(v->size()));
    }
  }
  return ok_status();
}

Status validate_named(const Subject& s, std::string_view name) {
  if (s.id.empty()) return key_error(name, "subject.id", "must not be empty");
  const std::pair<std::string_view, double> lengths[] = {
      {"arm.upper_arm_m", s.arm.upper_arm_m}, {"arm.forearm_m", s.arm.forearm_m}, {"arm.hand_m", s.arm.hand_m}};
  for (const auto& [key, v] : lengths) {
    if (!(std::isfinite(v) && v > 0.0 && v < 2.0)) {
      return key_error(name, key, "expected a length in metres in (0, 2), got " + std::to_string(v));
    }
  }
  const Vec3& sh = s.arm.shoulder_m;
  if (!(std::isfinite(sh.x) && std::isfinite(sh.y) && std::isfinite(sh.z))) {
    return key_error(name, "arm.shoulder_m", "expected finite coordinates");
  }
  return check_lengths(s, name);
}

void append_number(std::string& out, double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string_view text(buf, ec == std::errc{} ? static_cast<std::size_t>(end - buf) : 0);
  out += text;
  // A bare integer would still parse as a number; ".0" keeps floats visibly floats in the file.
  if (text.find_first_of(".eE") == std::string_view::npos && text.find("inf") == std::string_view::npos &&
      text.find("nan") == std::string_view::npos) {
    out += ".0";
  }
}

void append_array(std::string& out, std::string_view key, const std::vector<double>& v) {
  out += key;
  out += " = [";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i != 0) out += ", ";
    append_number(out, v[i]);
  }
  out += "]\n";
}

std::string quoted(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

std::string_view to_string(Hand hand) { return hand == Hand::right ? "right" : "left"; }

Result<Subject> parse_subject(std::string_view text, std::string_view name) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    return make_error(std::string(name) + ":" + std::to_string(e.source().begin.line) + ":" +
                      std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  Reader r{name, {}};
  Subject s;
  if (!r.only_keys(root, "", {"subject", "arm", "exo", "glove"}) || !read_subject_table(r, root, s) ||
      !read_arm(r, root, s) || !read_exo(r, root, s) || !read_glove(r, root, s)) {
    return make_error(r.err);
  }
  if (Status st = validate_named(s, name); !st) return st.error();
  return s;
}

Result<Subject> load_subject(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path + ": cannot open subject file", errno);
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_subject(buf.str(), path);
}

Status validate_subject(const Subject& subject) { return validate_named(subject, "subject"); }

std::string format_subject(const Subject& s) {
  std::string out;
  out += "[subject]\nid = " + quoted(s.id) + "\nhand = " + quoted(to_string(s.hand)) + "\n\n[arm]\n";
  append_array(out, "shoulder_m", {s.arm.shoulder_m.x, s.arm.shoulder_m.y, s.arm.shoulder_m.z});
  out += "upper_arm_m = ";
  append_number(out, s.arm.upper_arm_m);
  out += "\nforearm_m = ";
  append_number(out, s.arm.forearm_m);
  out += "\nhand_m = ";
  append_number(out, s.arm.hand_m);
  out += "\n\n[exo]\n";
  for (std::size_t a = 0; a < kArmAxes; ++a) {
    out += std::string(kArmAxisKeys[a]) + " = " + std::to_string(s.exo.channel[a]) + "\n";
  }
  append_array(out, "offset", s.exo.offset);
  append_array(out, "gain_deg", s.exo.gain_deg);
  out += "\n[glove]\nsensors = " + std::to_string(s.glove.sensors) + "\n";
  append_array(out, "offset", s.glove.offset);
  append_array(out, "gain_rad", s.glove.gain_rad);
  append_array(out, "flat_raw", s.glove.flat_raw);
  append_array(out, "fist_raw", s.glove.fist_raw);
  return out;
}

void glove_angles_rad(const GloveCalibration& glove, std::span<const double> raw, std::span<double> out) {
  const std::size_t n = std::min({raw.size(), out.size(), glove.sensors, glove.offset.size(), glove.gain_rad.size()});
  for (std::size_t i = 0; i < n; ++i) out[i] = glove_angle_rad(glove, i, raw[i]);
}

void glove_angles_rad(const GloveCalibration& glove, std::span<const std::uint16_t> raw, std::span<double> out) {
  const std::size_t n = std::min({raw.size(), out.size(), glove.sensors, glove.offset.size(), glove.gain_rad.size()});
  for (std::size_t i = 0; i < n; ++i) out[i] = glove_angle_rad(glove, i, static_cast<double>(raw[i]));
}

}  // namespace graspd::core
