// TOML look-ups for the importers' maps.
#include "importers/map_reader.hpp"

#include <cmath>

#include <toml++/toml.h>

namespace graspd::importers {
namespace {

const toml::node* lookup(const toml::table& root, std::string_view key) { return root.at_path(key).node(); }

}  // namespace

struct MapReader::Doc {
  toml::table root;
};

MapReader::MapReader(const std::string& path) : path_(path), doc_(std::make_unique<Doc>()) {
  try {
    doc_->root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    throw MapError{path + " line " + std::to_string(where.line) + " column " + std::to_string(where.column) + ": " +
                   std::string(e.description())};
  }
}

MapReader::~MapReader() = default;

void MapReader::fail(std::string_view key, const std::string& what) const {
  throw MapError{path_ + ": " + std::string(key) + ": " + what};
}

bool MapReader::has(std::string_view key) const { return lookup(doc_->root, key) != nullptr; }

std::optional<std::string> MapReader::opt_string(std::string_view key) const {
  const toml::node* n = lookup(doc_->root, key);
  if (n == nullptr) return std::nullopt;
  auto v = n->value_exact<std::string>();
  if (!v || v->empty()) fail(key, "expected a non-empty string");
  return *v;
}

std::string MapReader::string(std::string_view key) const {
  auto v = opt_string(key);
  if (!v) fail(key, "missing key");
  return *v;
}

std::optional<double> MapReader::opt_number(std::string_view key) const {
  const toml::node* n = lookup(doc_->root, key);
  if (n == nullptr) return std::nullopt;
  double out = 0.0;
  if (auto d = n->value_exact<double>()) {
    out = *d;
  } else if (auto i = n->value_exact<std::int64_t>()) {
    out = static_cast<double>(*i);
  } else {
    fail(key, "expected a number");
  }
  if (!std::isfinite(out)) fail(key, "expected a finite number");
  return out;
}

std::optional<std::int64_t> MapReader::opt_integer(std::string_view key) const {
  const toml::node* n = lookup(doc_->root, key);
  if (n == nullptr) return std::nullopt;
  auto v = n->value_exact<std::int64_t>();
  if (!v) fail(key, "expected an integer");
  return *v;
}

std::optional<core::Vec3> MapReader::opt_vec3(std::string_view key) const {
  const toml::node* n = lookup(doc_->root, key);
  if (n == nullptr) return std::nullopt;
  const toml::array* a = n->as_array();
  if (a == nullptr || a->size() != 3) fail(key, "expected an array of 3 numbers");
  double xyz[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(i);
    if (auto d = e.value_exact<double>()) {
      xyz[i] = *d;
    } else if (auto k = e.value_exact<std::int64_t>()) {
      xyz[i] = static_cast<double>(*k);
    } else {
      fail(key, "element " + std::to_string(i) + ": expected a number");
    }
    if (!std::isfinite(xyz[i])) fail(key, "element " + std::to_string(i) + ": expected a finite number");
  }
  return core::Vec3{xyz[0], xyz[1], xyz[2]};
}

std::optional<std::vector<std::string>> MapReader::opt_strings(std::string_view key, std::size_t count) const {
  const toml::node* n = lookup(doc_->root, key);
  if (n == nullptr) return std::nullopt;
  std::vector<std::string> out;
  if (auto s = n->value_exact<std::string>()) {
    out.push_back(*s);
  } else if (const toml::array* a = n->as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto s2 = a->get(i)->value_exact<std::string>();
      if (!s2 || s2->empty()) fail(key, "element " + std::to_string(i) + ": expected a non-empty string");
      out.push_back(*s2);
    }
  } else {
    fail(key, "expected a string or an array of strings");
  }
  if (out.empty()) fail(key, "expected at least one name");
  if (count > 0 && out.size() != count) {
    fail(key, "expected " + std::to_string(count) + " names, got " + std::to_string(out.size()));
  }
  return out;
}

std::vector<std::string> MapReader::strings(std::string_view key, std::size_t count) const {
  auto v = opt_strings(key, count);
  if (!v) fail(key, "missing key");
  return *v;
}

std::optional<SpreadCalibration> read_spread(const MapReader& r) {
  const auto flat = r.opt_number("hand.flat_spread_m");
  const auto fist = r.opt_number("hand.fist_spread_m");
  if (flat.has_value() != fist.has_value()) {
    r.fail(flat ? "hand.fist_spread_m" : "hand.flat_spread_m", "missing (give both spreads or neither)");
  }
  if (!flat) return std::nullopt;
  if (!(*flat > *fist && *fist >= 0.0))
    r.fail("hand.fist_spread_m", "must be >= 0 and smaller than hand.flat_spread_m");
  return SpreadCalibration{*flat, *fist, false};
}

SegmentParams read_segment(const MapReader& r) {
  SegmentParams p;
  if (auto v = r.opt_number("segment.rest_speed_m_s")) {
    if (!(*v > 0)) r.fail("segment.rest_speed_m_s", "must be > 0");
    p.rest_speed_m_s = *v;
  }
  const auto fraction = [&](const char* key, double& out) {
    out = r.opt_number(key).value_or(out);
    if (!(out > 0.0 && out < 1.0)) r.fail(key, "expected a number between 0 and 1");
  };
  fraction("segment.enter_fraction", p.enter_fraction);
  fraction("segment.leave_fraction", p.leave_fraction);
  if (!(p.leave_fraction > p.enter_fraction)) {
    r.fail("segment.leave_fraction", "must be larger than segment.enter_fraction");
  }
  return p;
}

}  // namespace graspd::importers
