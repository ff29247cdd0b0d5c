// Reading the importers' TOML maps (toml++): typed look-ups whose errors name the file and the key, e.g.
// `pillow.toml: hand.tips: expected 5 marker names`. Throws MapError; the importers turn it into a Result.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "importers/segment.hpp"
#include "importers/spread.hpp"

namespace graspd::importers {

struct MapError {
  std::string message;
};

class MapReader {
 public:
  // Parses the file; throws MapError naming the file, the line and the column of a syntax error.
  explicit MapReader(const std::string& path);
  ~MapReader();
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  // key = "section.name"; a missing optional key gives nullopt, a wrong type throws.
  std::string string(std::string_view key) const;
  std::optional<std::string> opt_string(std::string_view key) const;
  std::optional<double> opt_number(std::string_view key) const;
  std::optional<std::int64_t> opt_integer(std::string_view key) const;
  std::optional<core::Vec3> opt_vec3(std::string_view key) const;
  // An array of strings (or one string); `count` > 0 requires exactly that many.
  std::vector<std::string> strings(std::string_view key, std::size_t count = 0) const;
  std::optional<std::vector<std::string>> opt_strings(std::string_view key, std::size_t count = 0) const;
  bool has(std::string_view key) const;

  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  const std::string& path() const { return path_; }

 private:
  struct Doc;
  std::string path_;
  std::unique_ptr<Doc> doc_;
};

// hand.flat_spread_m and hand.fist_spread_m, both or neither.
std::optional<SpreadCalibration> read_spread(const MapReader& r);
// [segment] rest_speed_m_s, enter_fraction, leave_fraction (each optional; defaults in SegmentParams).
SegmentParams read_segment(const MapReader& r);

}  // namespace graspd::importers
