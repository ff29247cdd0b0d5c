// Qualisys Track Manager TSV export (3D data): the header lines (NO_OF_FRAMES, FREQUENCY, MARKER_NAMES, ...),
// then the `Frame Time <marker> X <marker> Y <marker> Z ...` table in millimetres. The column naming line and the
// Frame and Time columns are optional, as QTM's export options make them (without Time, a row's time is its index
// over FREQUENCY). Positions come out in metres; an empty or NaN cell is a dropout. Errors name the source, the
// line, and for a cell its column and marker.
#pragma once

#include <cstddef>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"

namespace graspd::importers {

// One marker's positions per frame (lab frame, metres); nullopt = not seen in that frame.
using MarkerTrack = std::vector<std::optional<core::Vec3>>;

struct MarkerTake {
  std::string source;  // the file, for messages
  double frequency_hz = 0.0;
  std::vector<std::string> names;             // MARKER_NAMES, in column order
  std::vector<std::string> trajectory_types;  // TRAJECTORY_TYPES when given (Measured, Mixed, ...)
  std::vector<double> time_s;                 // the Time column, per frame
  std::vector<MarkerTrack> tracks;            // tracks[marker][frame]
  std::size_t frames() const { return time_s.size(); }
  std::optional<std::size_t> index_of(std::string_view name) const;
};

core::Result<MarkerTake> parse_qualisys_tsv(std::istream& in, const std::string& source);
core::Result<MarkerTake> read_qualisys_tsv(const std::string& path);

}  // namespace graspd::importers
