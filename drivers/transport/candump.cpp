// candump log lines: parsing and formatting (see candump.hpp).
#include "drivers/transport/candump.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>

namespace graspd::drivers::transport {
namespace {

core::Error line_error(int line_no, const std::string& what) {
  return core::make_error("candump line " + std::to_string(line_no) + ": " + what);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_hex_u32(std::string_view s, std::uint32_t& out) {
  out = 0;
  for (char c : s) {
    const int v = hex_value(c);
    if (v < 0) return false;
    out = out * 16 + static_cast<std::uint32_t>(v);
  }
  return !s.empty();
}

// "(SECONDS.MICROS)" → ns.
bool parse_stamp(std::string_view tok, core::Nanos& out) {
  if (tok.size() < 5 || tok.front() != '(' || tok.back() != ')') return false;
  tok = tok.substr(1, tok.size() - 2);
  const auto dot = tok.find('.');
  if (dot == std::string_view::npos || dot == 0 || tok.size() - dot - 1 != 6) return false;
  long long secs = 0;
  long long micros = 0;
  auto a = std::from_chars(tok.data(), tok.data() + dot, secs);
  auto b = std::from_chars(tok.data() + dot + 1, tok.data() + tok.size(), micros);
  if (a.ec != std::errc() || a.ptr != tok.data() + dot || b.ec != std::errc() || b.ptr != tok.data() + tok.size() ||
      secs < 0 || secs > 9'000'000'000LL || micros < 0) {
    return false;
  }
  out = static_cast<core::Nanos>(secs) * core::kNsPerSec + micros * core::kNsPerUs;
  return true;
}

core::Status parse_frame(std::string_view tok, int line_no, CanFrame& f) {
  const auto hash = tok.find('#');
  if (hash == std::string_view::npos) return line_error(line_no, "frame '" + std::string(tok) + "' has no '#'");
  const std::string_view id = tok.substr(0, hash);
  std::string_view data = tok.substr(hash + 1);
  if (id.size() != 3 && id.size() != 8) {
    return line_error(line_no, "id '" + std::string(id) + "' must be 3 (standard) or 8 (extended) hex digits");
  }
  if (!parse_hex_u32(id, f.id)) return line_error(line_no, "id '" + std::string(id) + "' is not hex");
  f.extended = id.size() == 8;
  if (!f.extended && f.id > 0x7FF) return line_error(line_no, "standard id " + std::string(id) + " exceeds 7FF");
  if (f.extended && f.id > 0x1FFFFFFF) return line_error(line_no, "extended id " + std::string(id) + " exceeds 1FFFFFFF");
  if (!data.empty() && data[0] == '#') return line_error(line_no, "CAN FD frames (##) are not supported");
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) {
    return line_error(line_no, "remote (RTR) frames are not supported");
  }
  if (data.size() % 2 != 0) return line_error(line_no, "data has an odd number of hex digits");
  if (data.size() > 16) return line_error(line_no, "more than 8 data bytes (classic CAN)");
  f.dlc = static_cast<std::uint8_t>(data.size() / 2);
  for (std::size_t i = 0; i < f.dlc; ++i) {
    const int hi = hex_value(data[2 * i]);
    const int lo = hex_value(data[2 * i + 1]);
    if (hi < 0 || lo < 0) return line_error(line_no, "bad hex in data byte " + std::to_string(i));
    f.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return core::ok_status();
}

std::vector<std::string_view> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

core::Result<CandumpEntry> parse_candump_line(std::string_view line, int line_no) {
  const auto toks = tokens(line);
  if (toks.size() != 3) return line_error(line_no, "want '(SECONDS.MICROS) IFACE ID#DATA'");
  CandumpEntry e;
  e.line = line_no;
  if (!parse_stamp(toks[0], e.time_ns)) {
    return line_error(line_no, "bad timestamp '" + std::string(toks[0]) + "' (want (SECONDS.MICROS))");
  }
  e.interface = std::string(toks[1]);
  if (auto st = parse_frame(toks[2], line_no, e.frame); !st) return st.error();
  e.frame.host_ns = e.time_ns;
  return e;
}

core::Result<std::vector<CandumpEntry>> parse_candump(std::string_view text) {
  std::vector<CandumpEntry> out;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    const std::string_view line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    if (tokens(line).empty() || tokens(line)[0][0] == '#') continue;
    auto e = parse_candump_line(line, line_no);
    if (!e) return e.error();
    out.push_back(std::move(e.value()));
  }
  return out;
}

core::Result<std::vector<CandumpEntry>> load_candump(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(path + ": open: " + std::strerror(errno), errno);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto entries = parse_candump(text);
  if (!entries) return core::make_error(path + ": " + entries.error().message, entries.error().code);
  return entries;
}

std::string format_candump_line(const CandumpEntry& entry) {
  const core::Nanos t = entry.time_ns < 0 ? 0 : entry.time_ns;
  const core::Nanos us = t / core::kNsPerUs;
  char head[64];
  std::snprintf(head, sizeof head, "(%010lld.%06lld) ", static_cast<long long>(us / 1'000'000),
                static_cast<long long>(us % 1'000'000));
  char id[16];
  std::snprintf(id, sizeof id, entry.frame.extended ? "%08X#" : "%03X#", static_cast<unsigned>(entry.frame.id));
  std::string out = std::string(head) + entry.interface + " " + id;
  const std::uint8_t dlc = entry.frame.dlc > 8 ? 8 : entry.frame.dlc;
  for (std::size_t i = 0; i < dlc; ++i) {
    char b[3];
    std::snprintf(b, sizeof b, "%02X", entry.frame.data[i]);
    out += b;
  }
  return out;
}

}  // namespace graspd::drivers::transport
