// QTM TSV parser: tab-separated header lines, the column naming line, then one row per frame.
#include "importers/qualisys_tsv.hpp"

#include <cerrno>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

namespace graspd::importers {
namespace {

std::vector<std::string_view> split_tabs(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start));
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  while (out.size() > 1 && out.back().empty()) out.pop_back();  // QTM ends some lines with a tab
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// A cell: nullopt for a dropout (empty, NaN), else the number; false when it is neither.
bool parse_cell(std::string_view cell, std::optional<double>& out) {
  cell = trim(cell);
  out.reset();
  if (cell.empty() || cell == "NaN" || cell == "nan" || cell == "NAN" || cell == "-nan") return true;
  double v = 0.0;
  const auto [p, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (ec != std::errc() || p != cell.data() + cell.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

struct Fail {
  std::string what;
};

std::string at(const std::string& source, std::size_t line) { return source + " line " + std::to_string(line) + ": "; }

const char* axis_name(std::size_t k) { return k == 0 ? "X" : (k == 1 ? "Y" : "Z"); }

}  // namespace

std::optional<std::size_t> MarkerTake::index_of(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  return std::nullopt;
}

core::Result<MarkerTake> parse_qualisys_tsv(std::istream& in, const std::string& source) {
  MarkerTake take;
  take.source = source;
  std::map<std::string, std::pair<std::size_t, std::vector<std::string>>> header;  // key → (line, values)
  std::string line;
  std::size_t n = 0;
  bool table = false;
  while (std::getline(in, line)) {
    ++n;
    const auto cells = split_tabs(line);
    if (cells.size() == 1 && trim(cells[0]).empty()) continue;
    if (cells[0] == "Frame") {
      table = true;
      break;
    }
    if (!cells[0].empty() && (std::isdigit(static_cast<unsigned char>(cells[0][0])) != 0)) {
      return core::make_error(at(source, n) + "a data row before the column naming line (\"Frame\tTime\t<marker> X ...\")");
    }
    header[std::string(cells[0])] = {n, std::vector<std::string>(cells.begin() + 1, cells.end())};
  }
  if (!table) return core::make_error(source + ": no column naming line (\"Frame\tTime\t<marker> X ...\") found");

  const auto need = [&](const char* key) -> const std::pair<std::size_t, std::vector<std::string>>& {
    auto it = header.find(key);
    if (it == header.end() || it->second.second.empty()) throw Fail{source + ": header: " + key + " missing"};
    return it->second;
  };
  std::size_t frames_declared = 0;
  try {
    const auto& freq = need("FREQUENCY");
    std::optional<double> f;
    if (!parse_cell(freq.second[0], f) || !f || !(*f > 0.0)) {
      return core::make_error(at(source, freq.first) + "FREQUENCY: expected a positive number, got \"" + freq.second[0] + "\"");
    }
    take.frequency_hz = *f;
    const auto& nf = need("NO_OF_FRAMES");
    std::optional<double> v;
    if (!parse_cell(nf.second[0], v) || !v || *v < 0 || *v != std::floor(*v)) {
      return core::make_error(at(source, nf.first) + "NO_OF_FRAMES: expected a whole number, got \"" + nf.second[0] + "\"");
    }
    frames_declared = static_cast<std::size_t>(*v);
    take.names = need("MARKER_NAMES").second;
    if (auto it = header.find("NO_OF_MARKERS"); it != header.end() && !it->second.second.empty()) {
      if (it->second.second[0] != std::to_string(take.names.size())) {
        return core::make_error(at(source, it->second.first) + "NO_OF_MARKERS: says " + it->second.second[0] +
                                ", MARKER_NAMES lists " + std::to_string(take.names.size()));
      }
    }
    if (auto it = header.find("TRAJECTORY_TYPES"); it != header.end()) take.trajectory_types = it->second.second;
  } catch (const Fail& e) {
    return core::make_error(e.what);
  }

  // The column naming line: Frame, Time, then "<name> X", "<name> Y", "<name> Z" per marker in MARKER_NAMES order.
  const auto cols = split_tabs(line);
  const std::size_t want = 2 + 3 * take.names.size();
  if (cols.size() < 2 || cols[1] != "Time") return core::make_error(at(source, n) + "column 2: expected \"Time\"");
  for (std::size_t c = 2; c < cols.size() && c < want; ++c) {
    const std::size_t m = (c - 2) / 3;
    const std::string expect = take.names[m] + " " + axis_name((c - 2) % 3);
    if (cols[c] != expect) {
      return core::make_error(at(source, n) + "column " + std::to_string(c + 1) + ": expected \"" + expect + "\", got \"" +
                              std::string(cols[c]) + "\"");
    }
  }
  if (cols.size() != want) {
    return core::make_error(at(source, n) + std::to_string(cols.size()) + " columns, expected " + std::to_string(want) +
                            " (Frame, Time and X Y Z for each of the " + std::to_string(take.names.size()) + " markers)");
  }

  take.tracks.assign(take.names.size(), {});
  for (auto& t : take.tracks) t.reserve(frames_declared);
  take.time_s.reserve(frames_declared);
  while (std::getline(in, line)) {
    ++n;
    const auto cells = split_tabs(line);
    if (cells.size() == 1 && trim(cells[0]).empty()) continue;
    if (cells.size() != want) {
      return core::make_error(at(source, n) + std::to_string(cells.size()) + " columns, expected " + std::to_string(want));
    }
    std::optional<double> time;
    if (!parse_cell(cells[1], time) || !time) {
      return core::make_error(at(source, n) + "column 2 (Time): expected a number, got \"" + std::string(cells[1]) + "\"");
    }
    if (!take.time_s.empty() && !(*time > take.time_s.back())) {
      return core::make_error(at(source, n) + "column 2 (Time): " + std::string(cells[1]) + " is not after the previous row's");
    }
    take.time_s.push_back(*time);
    for (std::size_t m = 0; m < take.names.size(); ++m) {
      std::optional<double> xyz[3];
      bool seen = true;
      for (std::size_t k = 0; k < 3; ++k) {
        const std::size_t c = 2 + 3 * m + k;
        if (!parse_cell(cells[c], xyz[k])) {
          return core::make_error(at(source, n) + "column " + std::to_string(c + 1) + " (" + take.names[m] + " " +
                                  axis_name(k) + "): expected a number in mm, empty or NaN, got \"" + std::string(cells[c]) + "\"");
        }
        seen = seen && xyz[k].has_value();
      }
      take.tracks[m].push_back(seen ? std::optional<core::Vec3>(core::Vec3{*xyz[0], *xyz[1], *xyz[2]} * 1e-3) : std::nullopt);
    }
  }
  if (in.bad()) return core::make_error(source + ": read error");
  if (take.time_s.size() != frames_declared) {
    return core::make_error(source + ": header: NO_OF_FRAMES says " + std::to_string(frames_declared) + ", the table has " +
                            std::to_string(take.time_s.size()) + " rows");
  }
  return take;
}

core::Result<MarkerTake> read_qualisys_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open for reading: " + std::strerror(errno), errno);
  return parse_qualisys_tsv(in, path);
}

}  // namespace graspd::importers
