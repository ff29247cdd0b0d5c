// XDF 1.0 files (Extensible Data Format, the Lab Streaming Layer's file format, as LabRecorder writes it and pyxdf,
// MNE, EEGLAB and libxdf read it): a byte encoder over streams held in memory (pure, no I/O), and a thin file
// writer (temp file, fsync, rename). The layout graspd writes is docs/xdf-export.md.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "recorder/file_sink.hpp"

namespace graspd::recorder::xdf {

// The chunk tags of XDF 1.0.
enum class Tag : std::uint16_t {
  file_header = 1,
  stream_header = 2,
  samples = 3,
  clock_offset = 4,
  boundary = 5,
  stream_footer = 6,
};

// The 16 bytes of every Boundary chunk (the XDF specification's fixed UUID).
inline constexpr std::uint8_t kBoundaryUuid[16] = {0x43, 0xA5, 0x46, 0xDC, 0xCB, 0xF5, 0x41, 0x0F,
                                                  0xB3, 0x0E, 0xD5, 0x46, 0x73, 0x83, 0xCB, 0xE4};

// double64: values as IEEE doubles; int16: values that must be whole numbers in [-32768, 32767] (device counts);
// string: one string a channel.
enum class Format { double64, int16, string };

struct Channel {
  std::string label;
  std::string unit;  // empty: no <unit> element
  std::string type;  // empty: no <type> element
};

// One stream: its header fields and all its samples. Numeric streams hold channels.size() values a sample in
// `values` (sample-major); string streams hold channels.size() strings a sample in `strings`.
struct Stream {
  std::uint32_t id = 0;  // unique in the file
  std::string name, type, source_id;
  Format format = Format::double64;
  double nominal_srate = 0;  // Hz; 0 = irregular
  std::vector<Channel> channels;
  std::vector<double> times_s;  // one a sample, seconds, non-decreasing
  std::vector<double> values;
  std::vector<std::string> strings;

  std::size_t samples() const { return times_s.size(); }
};

struct File {
  std::vector<Stream> streams;
  std::string datetime;  // FileHeader <datetime> (ISO 8601); empty: none
};

struct EncodeOptions {
  double chunk_seconds = 1.0;     // a Samples chunk holds one stream's samples of one such window
  double boundary_seconds = 10.0;  // a Boundary chunk after every this much of the file's time
  double clock_offset_seconds = 5.0;  // a ClockOffset chunk (offset 0) per stream at its start, this often, and its end
};

// The bytes of the file: "XDF:", the FileHeader, every StreamHeader, then per window of chunk_seconds from the
// earliest sample on, one Samples chunk for each stream with samples in it (streams in file order), ClockOffset
// and Boundary chunks as `options` say, and every StreamFooter. Fails, naming the stream and the field, when a
// stream's values or strings do not match its channels and samples, its times decrease or are not finite, or two
// streams share an id.
core::Result<std::vector<std::uint8_t>> encode(const File& file, const EncodeOptions& options = {});

// The XDF variable-length integer: a byte 1, 4 or 8 (how many bytes follow), then the value little-endian in
// that many bytes (the fewest that hold it).
void put_varlen(std::vector<std::uint8_t>& out, std::uint64_t value);

// Text for XML content: & < > " ' escaped.
std::string xml_escape(std::string_view text);

// encode() then write_file_atomically (<path>.tmp, fsync, rename, fsync of the directory). Errors name the path.
core::Status write_file(const std::string& path, const File& file, FileSystem& fs = PosixFileSystem::instance(),
                        const EncodeOptions& options = {});

}  // namespace graspd::recorder::xdf
