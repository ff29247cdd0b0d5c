// QTM TSV parser: tab-separated header lines, the column naming line, then one row per frame.
#include "importers/qualisys_tsv.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

namespace graspd::importers {
namespace {

// A line's tab-separated cells. Header and naming lines drop their trailing empty cells (QTM ends some lines with
// a tab); data rows keep them, since a dropout of the last marker is empty cells at the end of the row.
std::vector<std::string_view> split_tabs(std::string_view line, bool drop_trailing_empty = true) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start));
    if (tab == std::string_view::npos) break;
    start = tab + 1;
  }
  while (drop_trailing_empty && out.size() > 1 && out.back().empty()) out.pop_back();
  return out;
}

// A data row's cells: `want` of them, after one trailing tab if the row has it.
std::vector<std::string_view> row_cells(std::string_view line, std::size_t want) {
  std::vector<std::string_view> cells = split_tabs(line, false);
  if (cells.size() == want + 1 && cells.back().empty()) cells.pop_back();
  return cells;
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

// A parse failure: the message names the source and the line.
struct Fail {
  std::string what;
};

const char* axis_name(std::size_t k) { return k == 0 ? "X" : (k == 1 ? "Y" : "Z"); }

// Reads lines, counting them, and fails with "SOURCE line N: ...".
struct LineReader {
  std::istream& in;
  const std::string& source;
  std::size_t n = 0;
  std::string line;

  bool next() {
    ++n;
    return static_cast<bool>(std::getline(in, line));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw Fail{source + " line " + std::to_string(n) + ": " + what};
  }
};

struct HeaderValue {
  std::size_t line = 0;
  std::vector<std::string> values;
};

bool blank(const std::vector<std::string_view>& cells) { return cells.size() == 1 && trim(cells[0]).empty(); }

// Where the header ends: at the column naming line, or (exports without one) at the first data row; either is left
// in r.line.
enum class HeaderEnd { naming_line, data_row };

bool is_data_row(const std::vector<std::string_view>& cells) {
  const std::string_view c = trim(cells[0]);
  return !c.empty() && (std::isdigit(static_cast<unsigned char>(c[0])) != 0 || c[0] == '-' || c[0] == '.');
}

std::map<std::string, HeaderValue> read_header(LineReader& r, HeaderEnd& end) {
  std::map<std::string, HeaderValue> header;
  while (r.next()) {
    const auto cells = split_tabs(r.line);
    if (blank(cells)) continue;
    const auto names = header.find("MARKER_NAMES");
    const bool naming = cells[0] == "Frame" || (names != header.end() && !names->second.values.empty() &&
                                                cells[0] == names->second.values[0] + " X");
    if (naming || is_data_row(cells)) {
      end = naming ? HeaderEnd::naming_line : HeaderEnd::data_row;
      return header;
    }
    header[std::string(cells[0])] = {r.n, std::vector<std::string>(cells.begin() + 1, cells.end())};
  }
  throw Fail{r.source + ": no column naming line (\"Frame\tTime\t<marker> X ...\") and no data rows found"};
}

// FREQUENCY, MARKER_NAMES (checked against NO_OF_MARKERS), TRAJECTORY_TYPES; returns NO_OF_FRAMES.
std::size_t take_header(const std::map<std::string, HeaderValue>& header, const std::string& source, MarkerTake& take) {
  const auto need = [&](const char* key) -> const HeaderValue& {
    auto it = header.find(key);
    if (it == header.end() || it->second.values.empty()) throw Fail{source + ": header: " + key + " missing"};
    return it->second;
  };
  const auto bad = [&](const HeaderValue& h, const std::string& what) {
    return Fail{source + " line " + std::to_string(h.line) + ": " + what + ", got \"" + h.values[0] + "\""};
  };
  const HeaderValue& freq = need("FREQUENCY");
  std::optional<double> f;
  if (!parse_cell(freq.values[0], f) || !f || !(*f > 0.0)) throw bad(freq, "FREQUENCY: expected a positive number");
  take.frequency_hz = *f;
  const HeaderValue& nf = need("NO_OF_FRAMES");
  std::optional<double> v;
  if (!parse_cell(nf.values[0], v) || !v || *v < 0 || *v > 1e9 || *v != std::floor(*v)) {
    throw bad(nf, "NO_OF_FRAMES: expected a whole number up to 10^9");
  }
  take.names = need("MARKER_NAMES").values;
  if (auto it = header.find("NO_OF_MARKERS"); it != header.end() && !it->second.values.empty()) {
    if (it->second.values[0] != std::to_string(take.names.size())) {
      throw Fail{source + " line " + std::to_string(it->second.line) + ": NO_OF_MARKERS: says " + it->second.values[0] +
                 ", MARKER_NAMES lists " + std::to_string(take.names.size())};
    }
  }
  if (auto it = header.find("TRAJECTORY_TYPES"); it != header.end()) take.trajectory_types = it->second.values;
  return static_cast<std::size_t>(*v);
}

// The column naming line: [Frame, Time,] then "<name> X", "<name> Y", "<name> Z" per marker in MARKER_NAMES order.
// Returns the column of the first marker: 2 with Frame and Time, 0 without.
std::size_t check_columns(const LineReader& r, const MarkerTake& take) {
  const auto cols = split_tabs(r.line);
  const std::size_t first = cols[0] == "Frame" ? 2 : 0;
  const std::size_t want = first + 3 * take.names.size();
  if (first == 2 && (cols.size() < 2 || cols[1] != "Time")) r.fail("column 2: expected \"Time\"");
  for (std::size_t c = first; c < cols.size() && c < want; ++c) {
    const std::string expect = take.names[(c - first) / 3] + " " + axis_name((c - first) % 3);
    if (cols[c] != expect) {
      r.fail("column " + std::to_string(c + 1) + ": expected \"" + expect + "\", got \"" + std::string(cols[c]) + "\"");
    }
  }
  if (cols.size() != want) {
    r.fail(std::to_string(cols.size()) + " columns, expected " + std::to_string(want) + " (" +
           (first == 2 ? "Frame, Time and " : "") + "X Y Z for each of the " + std::to_string(take.names.size()) +
           " markers)");
  }
  return first;
}

// An export without a column naming line: the first row says whether Frame and Time are there (2 + 3N cells) or
// not (3N cells).
std::size_t columns_from_row(const LineReader& r, const MarkerTake& take) {
  const std::size_t markers = 3 * take.names.size();
  const auto cells = split_tabs(r.line, false);
  const auto fits = [&](std::size_t want) { return row_cells(r.line, want).size() == want; };
  if (fits(markers + 2)) return 2;
  if (fits(markers)) return 0;
  r.fail(std::to_string(cells.size()) + " columns, expected " + std::to_string(markers + 2) +
         " (Frame, Time and X Y Z " + "for each of the " + std::to_string(take.names.size()) + " markers) or " +
         std::to_string(markers) + " (X Y Z only)");
}

// One data row: its time (the Time column, or the row's index over FREQUENCY when there is none), and each marker's
// position (millimetres in the file, metres out) or a dropout.
void read_row(const LineReader& r, std::size_t first, MarkerTake& take) {
  const std::size_t want = first + 3 * take.names.size();
  const std::vector<std::string_view> cells = row_cells(r.line, want);
  if (cells.size() != want) r.fail(std::to_string(cells.size()) + " columns, expected " + std::to_string(want));
  std::optional<double> time = static_cast<double>(take.time_s.size()) / take.frequency_hz;
  if (first == 2) {
    if (!parse_cell(cells[1], time) || !time) {
      r.fail("column 2 (Time): expected a number, got \"" + std::string(cells[1]) + "\"");
    }
    if (!take.time_s.empty() && !(*time > take.time_s.back())) {
      r.fail("column 2 (Time): " + std::string(cells[1]) + " is not after the previous row's");
    }
  }
  take.time_s.push_back(*time);
  for (std::size_t m = 0; m < take.names.size(); ++m) {
    std::optional<double> xyz[3];
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = first + 3 * m + k;
      if (!parse_cell(cells[c], xyz[k])) {
        r.fail("column " + std::to_string(c + 1) + " (" + take.names[m] + " " + axis_name(k) +
               "): expected a number in mm, empty or NaN, got \"" + std::string(cells[c]) + "\"");
      }
    }
    const bool seen = xyz[0] && xyz[1] && xyz[2];
    take.tracks[m].push_back(seen ? std::optional(core::Vec3{*xyz[0], *xyz[1], *xyz[2]} * 1e-3) : std::nullopt);
  }
}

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
  LineReader r{in, source, 0, {}};
  try {
    HeaderEnd end = HeaderEnd::naming_line;
    const std::size_t frames_declared = take_header(read_header(r, end), source, take);
    const std::size_t first = end == HeaderEnd::naming_line ? check_columns(r, take) : columns_from_row(r, take);
    take.tracks.assign(take.names.size(), {});
    const std::size_t expect = std::min<std::size_t>(frames_declared, 1u << 20);  // the header is not trusted further
    for (auto& t : take.tracks) t.reserve(expect);
    take.time_s.reserve(expect);
    if (end == HeaderEnd::data_row) read_row(r, first, take);
    while (r.next()) {
      if (!blank(split_tabs(r.line))) read_row(r, first, take);
    }
    if (in.bad()) return core::make_error(source + ": read error");
    if (take.time_s.size() != frames_declared) {
      return core::make_error(source + ": header: NO_OF_FRAMES says " + std::to_string(frames_declared) +
                              ", the table has " + std::to_string(take.time_s.size()) + " rows");
    }
  } catch (const Fail& e) {
    return core::make_error(e.what);
  }
  return take;
}

core::Result<MarkerTake> read_qualisys_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return core::make_error(path + ": cannot open for reading: " + std::strerror(errno), errno);
  return parse_qualisys_tsv(in, path);
}

}  // namespace graspd::importers
