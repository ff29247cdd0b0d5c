// The capture file of DESIGN.md: a text log of the bytes both ways between host and device, with host times.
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

// Parses a whole capture. Errors name the line number and what is wrong with it.
core::Result<Capture> parse_capture(std::string_view text);

// Formatting, exactly as parse_capture reads it.
std::string format_capture_header(const CaptureHeader& header);
std::string format_capture_chunk(const CaptureChunk& chunk);

}  // namespace graspd::drivers::transport
