// The capture file (docs/capture-files.md): a text log of the bytes both ways between host and device, with host times.
//   # graspd-capture 1
//   # device: cyberglove
//   # sensors: 22
//   0.000000 > 03
//   0.051200 < 03 00
// Pure parsing and formatting here; CaptureWriter (capture_writer.hpp) does the file I/O.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"

namespace graspd::drivers::transport {

enum class Direction { from_device /* '<' */, to_device /* '>' */ };

struct CaptureChunk {
  core::Nanos t_ns = 0;  // since the capture's start, host monotonic, microsecond precision in the file
  Direction dir = Direction::from_device;
  std::vector<std::uint8_t> bytes;
  int line = 0;  // 1-based line in the text it was parsed from (for messages); 0 when not parsed
};

// The `# key: value` lines, in file order; unknown keys are kept.
struct CaptureHeader {
  int version = 1;
  std::vector<std::pair<std::string, std::string>> keys;

  std::optional<std::string> get(std::string_view key) const;
  std::optional<long> get_int(std::string_view key) const;  // nullopt when absent or not an integer
  void set(std::string key, std::string value);             // replaces or appends
};

struct Capture {
  CaptureHeader header;
  std::vector<CaptureChunk> chunks;

  // All device→host bytes in order (what an offline decoder reads).
  std::vector<std::uint8_t> device_bytes() const;
};

// True when the bytes start with "# graspd-capture".
bool looks_like_capture(std::span<const std::uint8_t> head);

// Reads a file that is either a capture (by its first line) or raw device bytes. Raw bytes become one
// from_device chunk at t = 0 with an empty header (device_bytes() then gives the file back). Errors name the path
// (and the line, for a malformed capture).
core::Result<Capture> load_capture_or_raw(const std::string& path);

// Lower-case hex, bytes separated by one space ("03 00 1a"), as in the capture lines and in messages.
std::string to_hex(std::span<const std::uint8_t> bytes);

// Parses a whole capture. Errors name the line number and what is wrong with it. The first line must be
// "# graspd-capture 1"; then `# key: value` lines (anywhere; kept in order, unknown keys too), blank lines, and
// `SECONDS.MICROS DIR HEX...` lines (times non-decreasing, at least one byte, hex pairs separated by spaces).
core::Result<Capture> parse_capture(std::string_view text);

// Formatting, exactly as parse_capture reads it.
std::string format_capture_header(const CaptureHeader& header);
std::string format_capture_chunk(const CaptureChunk& chunk);

}  // namespace graspd::drivers::transport
