// Parsing and formatting of the capture text format (capture.hpp), and loading capture-or-raw files.
#include "drivers/transport/capture.hpp"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace graspd::drivers::transport {
namespace {

constexpr std::string_view kMagic = "# graspd-capture";

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

core::Error line_error(int line_no, const std::string& what) {
  return core::make_error("capture line " + std::to_string(line_no) + ": " + what);
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// "SECONDS.MICROS" → ns; exactly six fraction digits are written, 1..9 accepted.
bool parse_time(std::string_view tok, core::Nanos& out) {
  const auto dot = tok.find('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 >= tok.size()) return false;
  const std::string_view whole = tok.substr(0, dot);
  const std::string_view frac = tok.substr(dot + 1);
  if (frac.size() > 9) return false;
  long long secs = 0;
  auto [p, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), secs);
  if (ec != std::errc() || p != whole.data() + whole.size() || secs < 0 || secs > 9'000'000'000LL) return false;
  core::Nanos frac_ns = 0;
  for (std::size_t i = 0; i < 9; ++i) {
    int d = 0;
    if (i < frac.size()) {
      if (frac[i] < '0' || frac[i] > '9') return false;
      d = frac[i] - '0';
    }
    frac_ns = frac_ns * 10 + d;
  }
  out = static_cast<core::Nanos>(secs) * core::kNsPerSec + frac_ns;
  return true;
}

core::Status parse_hex_bytes(std::string_view text, int line_no, std::vector<std::uint8_t>& out) {
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == ' ' || text[i] == '\t') {
      ++i;
      continue;
    }
    const int hi = hex_value(text[i]);
    const int lo = i + 1 < text.size() ? hex_value(text[i + 1]) : -1;
    const bool separated = i + 2 >= text.size() || text[i + 2] == ' ' || text[i + 2] == '\t';
    if (hi < 0 || lo < 0 || !separated) {
      return line_error(line_no, "bad hex byte at column " + std::to_string(i + 1) + " of the data");
    }
    out.push_back(static_cast<std::uint8_t>(hi * 16 + lo));
    i += 2;
  }
  if (out.empty()) return line_error(line_no, "chunk has no bytes");
  return core::ok_status();
}

core::Result<CaptureChunk> parse_chunk_line(std::string_view line, int line_no) {
  const auto sp = line.find_first_of(" \t");
  if (sp == std::string_view::npos) return line_error(line_no, "expected `SECONDS.MICROS DIR HEX...`");
  CaptureChunk chunk;
  chunk.line = line_no;
  if (!parse_time(line.substr(0, sp), chunk.t_ns)) {
    return line_error(line_no, "bad time '" + std::string(line.substr(0, sp)) + "' (want SECONDS.MICROS)");
  }
  std::string_view rest = trim(line.substr(sp));
  if (rest.empty() || (rest[0] != '<' && rest[0] != '>') ||
      (rest.size() > 1 && rest[1] != ' ' && rest[1] != '\t')) {
    return line_error(line_no, "direction must be '<' or '>'");
  }
  chunk.dir = rest[0] == '<' ? Direction::from_device : Direction::to_device;
  auto st = parse_hex_bytes(rest.substr(1), line_no, chunk.bytes);
  if (!st) return st.error();
  return chunk;
}

core::Status parse_key_line(std::string_view line, int line_no, CaptureHeader& header) {
  std::string_view body = trim(line.substr(1));
  const auto colon = body.find(':');
  if (colon == std::string_view::npos) return core::ok_status();  // a plain comment
  const std::string_view key = trim(body.substr(0, colon));
  if (key.empty() || key.find_first_of(" \t") != std::string_view::npos) return core::ok_status();
  header.keys.emplace_back(std::string(key), std::string(trim(body.substr(colon + 1))));
  (void)line_no;
  return core::ok_status();
}

core::Status parse_magic(std::string_view first, CaptureHeader& header) {
  if (first.substr(0, kMagic.size()) != kMagic) {
    return line_error(1, "not a capture: first line must be '# graspd-capture 1'");
  }
  const std::string_view ver = trim(first.substr(kMagic.size()));
  int v = 0;
  auto [p, ec] = std::from_chars(ver.data(), ver.data() + ver.size(), v);
  if (ec != std::errc() || p != ver.data() + ver.size()) return line_error(1, "bad capture version");
  if (v != 1) return line_error(1, "unsupported capture version " + std::to_string(v) + " (this reads 1)");
  header.version = v;
  return core::ok_status();
}

}  // namespace

std::optional<std::string> CaptureHeader::get(std::string_view key) const {
  for (const auto& [k, v] : keys) {
    if (k == key) return v;
  }
  return std::nullopt;
}

std::optional<long> CaptureHeader::get_int(std::string_view key) const {
  const auto v = get(key);
  if (!v || v->empty()) return std::nullopt;
  long out = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || p != v->data() + v->size()) return std::nullopt;
  return out;
}

void CaptureHeader::set(std::string key, std::string value) {
  for (auto& [k, v] : keys) {
    if (k == key) {
      v = std::move(value);
      return;
    }
  }
  keys.emplace_back(std::move(key), std::move(value));
}

std::vector<std::uint8_t> Capture::device_bytes() const {
  std::vector<std::uint8_t> out;
  for (const auto& c : chunks) {
    if (c.dir == Direction::from_device) out.insert(out.end(), c.bytes.begin(), c.bytes.end());
  }
  return out;
}

bool looks_like_capture(std::span<const std::uint8_t> head) {
  if (head.size() < kMagic.size()) return false;
  return std::memcmp(head.data(), kMagic.data(), kMagic.size()) == 0;
}

core::Result<Capture> parse_capture(std::string_view text) {
  Capture cap;
  int line_no = 0;
  core::Nanos last_t = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    const std::string_view raw = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line_no == 1) {
      if (auto st = parse_magic(line, cap.header); !st) return st.error();
      continue;
    }
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (auto st = parse_key_line(line, line_no, cap.header); !st) return st.error();
      continue;
    }
    auto chunk = parse_chunk_line(line, line_no);
    if (!chunk) return chunk.error();
    if (chunk->t_ns < last_t) return line_error(line_no, "time goes backwards");
    last_t = chunk->t_ns;
    cap.chunks.push_back(std::move(chunk.value()));
  }
  if (line_no == 0) return line_error(1, "empty file (want '# graspd-capture 1')");
  return cap;
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 3);
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i) out += ' ';
    out += kDigits[bytes[i] >> 4];
    out += kDigits[bytes[i] & 0xF];
  }
  return out;
}

std::string format_capture_header(const CaptureHeader& header) {
  std::string out = std::string(kMagic) + " " + std::to_string(header.version) + "\n";
  for (const auto& [k, v] : header.keys) out += "# " + k + ": " + v + "\n";
  return out;
}

std::string format_capture_chunk(const CaptureChunk& chunk) {
  const core::Nanos t = chunk.t_ns < 0 ? 0 : chunk.t_ns;
  const core::Nanos us = t / core::kNsPerUs;
  char stamp[40];
  std::snprintf(stamp, sizeof stamp, "%lld.%06lld", static_cast<long long>(us / 1'000'000),
                static_cast<long long>(us % 1'000'000));
  return std::string(stamp) + (chunk.dir == Direction::from_device ? " < " : " > ") + to_hex(chunk.bytes) + "\n";
}

core::Result<Capture> load_capture_or_raw(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::make_error(path + ": open: " + std::strerror(errno), errno);
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return core::make_error(path + ": read failed", EIO);
  const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
  if (looks_like_capture({p, data.size()})) {
    auto cap = parse_capture(data);
    if (!cap) return core::make_error(path + ": " + cap.error().message, cap.error().code);
    return cap;
  }
  Capture cap;
  if (!data.empty()) cap.chunks.push_back(CaptureChunk{0, Direction::from_device, {p, p + data.size()}, 0});
  return cap;
}

}  // namespace graspd::drivers::transport
