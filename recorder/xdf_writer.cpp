// XDF 1.0 encoder and file writer (docs/xdf-export.md).
#include "recorder/xdf_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <fmt/format.h>

namespace graspd::recorder::xdf {
namespace {

void put_u8(std::vector<std::uint8_t>& out, std::uint8_t v) { out.push_back(v); }

template <typename T>
void put_le(std::vector<std::uint8_t>& out, T v) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));  // x86-64 and every Debian target graspd builds for are little-endian
  out.insert(out.end(), bytes, bytes + sizeof(T));
}

// A chunk: [varlen length of tag + content][u16 tag][content].
void put_chunk(std::vector<std::uint8_t>& out, Tag tag, std::span<const std::uint8_t> content) {
  put_varlen(out, content.size() + 2);
  put_le<std::uint16_t>(out, static_cast<std::uint16_t>(tag));
  out.insert(out.end(), content.begin(), content.end());
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// Shortest text that reads back to the same double.
std::string num(double v) { return fmt::format("{}", v); }

std::string format_name(Format f) {
  switch (f) {
    case Format::string: return "string";
    case Format::int16: return "int16";
    case Format::double64: break;
  }
  return "double64";
}

std::string stream_header_xml(const Stream& s) {
  std::string x = "<?xml version=\"1.0\"?>\n<info>";
  x += "<name>" + xml_escape(s.name) + "</name>";
  x += "<type>" + xml_escape(s.type) + "</type>";
  x += fmt::format("<channel_count>{}</channel_count>", s.channels.size());
  x += "<nominal_srate>" + num(s.nominal_srate) + "</nominal_srate>";
  x += "<channel_format>" + format_name(s.format) + "</channel_format>";
  x += "<source_id>" + xml_escape(s.source_id) + "</source_id>";
  // created_at: LSL puts the outlet's creation time here; a stream exported from a recording starts at its first
  // sample.
  x += "<version>1.1</version><created_at>" + num(s.samples() ? s.times_s.front() : 0.0) + "</created_at>";
  x += "<uid>" + xml_escape(fmt::format("{}-{}", s.source_id, s.id)) + "</uid>";
  x += "<desc><channels>";
  for (const Channel& c : s.channels) {
    x += "<channel><label>" + xml_escape(c.label) + "</label>";
    if (!c.unit.empty()) x += "<unit>" + xml_escape(c.unit) + "</unit>";
    if (!c.type.empty()) x += "<type>" + xml_escape(c.type) + "</type>";
    x += "</channel>";
  }
  x += "</channels><acquisition><manufacturer>graspd</manufacturer></acquisition></desc></info>";
  return x;
}

std::string stream_footer_xml(const Stream& s, const std::vector<double>& offset_times) {
  std::string x = "<?xml version=\"1.0\"?>\n<info>";
  const double first = s.samples() ? s.times_s.front() : 0.0, last = s.samples() ? s.times_s.back() : 0.0;
  x += "<first_timestamp>" + num(first) + "</first_timestamp>";
  x += "<last_timestamp>" + num(last) + "</last_timestamp>";
  x += fmt::format("<sample_count>{}</sample_count>", s.samples());
  const double span = last - first;
  const double measured = s.samples() > 1 && span > 0 ? static_cast<double>(s.samples() - 1) / span : 0.0;
  x += "<measured_srate>" + num(measured) + "</measured_srate>";
  x += "<clock_offsets>";
  for (double t : offset_times) x += "<offset><time>" + num(t) + "</time><value>0</value></offset>";
  x += "</clock_offsets></info>";
  return x;
}

core::Status check(const File& file) {
  std::set<std::uint32_t> ids;
  for (const Stream& s : file.streams) {
    const std::string who = fmt::format("xdf stream {} ({})", s.id, s.name);
    if (!ids.insert(s.id).second) return core::make_error(who + ": id: used by an earlier stream");
    if (s.channels.empty()) return core::make_error(who + ": channels: a stream needs at least one channel");
    const std::size_t want = s.samples() * s.channels.size();
    const std::size_t have = s.format == Format::string ? s.strings.size() : s.values.size();
    const char* field = s.format == Format::string ? "strings" : "values";
    if (have != want) {
      return core::make_error(fmt::format("{}: {}: {} entries, {} samples x {} channels need {}", who, field, have,
                                          s.samples(), s.channels.size(), want));
    }
    if (s.format == Format::string && !s.values.empty()) return core::make_error(who + ": values: a string stream has none");
    if (s.format != Format::string && !s.strings.empty()) return core::make_error(who + ": strings: a numeric stream has none");
    if (s.format == Format::int16) {
      for (std::size_t i = 0; i < s.values.size(); ++i) {
        const double v = s.values[i];
        if (!(v >= -32768.0 && v <= 32767.0) || v != std::floor(v)) {
          return core::make_error(fmt::format("{}: values[{}] (sample {}, channel {}): {} is not an int16", who, i,
                                              i / s.channels.size(), s.channels[i % s.channels.size()].label, v));
        }
      }
    }
    if (!std::isfinite(s.nominal_srate) || s.nominal_srate < 0) {
      return core::make_error(fmt::format("{}: nominal_srate: {} is not a finite rate >= 0", who, s.nominal_srate));
    }
    for (std::size_t i = 0; i < s.samples(); ++i) {
      if (!std::isfinite(s.times_s[i])) return core::make_error(fmt::format("{}: times_s[{}]: not finite", who, i));
      if (i > 0 && s.times_s[i] < s.times_s[i - 1]) {
        return core::make_error(fmt::format("{}: times_s[{}]: {} is before the sample before it ({})", who, i,
                                            num(s.times_s[i]), num(s.times_s[i - 1])));
      }
    }
  }
  return core::ok_status();
}

void put_samples(std::vector<std::uint8_t>& out, const Stream& s, std::size_t begin, std::size_t end) {
  std::vector<std::uint8_t> c;
  put_le<std::uint32_t>(c, s.id);
  put_varlen(c, end - begin);
  const std::size_t n = s.channels.size();
  for (std::size_t i = begin; i < end; ++i) {
    put_u8(c, 8);  // every sample carries its own time stamp: device samples are not evenly spaced
    put_le<double>(c, s.times_s[i]);
    for (std::size_t k = 0; k < n; ++k) {
      if (s.format == Format::string) {
        const std::string& v = s.strings[i * n + k];
        put_varlen(c, v.size());
        c.insert(c.end(), v.begin(), v.end());
      } else if (s.format == Format::int16) {
        put_le<std::int16_t>(c, static_cast<std::int16_t>(s.values[i * n + k]));
      } else {
        put_le<double>(c, s.values[i * n + k]);
      }
    }
  }
  put_chunk(out, Tag::samples, c);
}

void put_clock_offset(std::vector<std::uint8_t>& out, const Stream& s, double t, std::vector<double>& times) {
  std::vector<std::uint8_t> c;
  put_le<std::uint32_t>(c, s.id);
  put_le<double>(c, t);
  put_le<double>(c, 0.0);  // the stream's clock is the file's clock (docs/xdf-export.md "Clocks")
  put_chunk(out, Tag::clock_offset, c);
  times.push_back(t);
}

}  // namespace

void put_varlen(std::vector<std::uint8_t>& out, std::uint64_t value) {
  if (value <= 0xFF) {
    put_u8(out, 1);
    put_u8(out, static_cast<std::uint8_t>(value));
  } else if (value <= 0xFFFFFFFFu) {
    put_u8(out, 4);
    put_le<std::uint32_t>(out, static_cast<std::uint32_t>(value));
  } else {
    put_u8(out, 8);
    put_le<std::uint64_t>(out, value);
  }
}

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

core::Result<std::vector<std::uint8_t>> encode(const File& file, const EncodeOptions& options) {
  if (auto st = check(file); !st) return st.error();
  if (!(options.chunk_seconds > 0) || !(options.boundary_seconds > 0) || !(options.clock_offset_seconds > 0)) {
    return core::make_error("xdf encode options: chunk_seconds, boundary_seconds and clock_offset_seconds must be > 0");
  }
  std::vector<std::uint8_t> out{'X', 'D', 'F', ':'};
  std::string header = "<?xml version=\"1.0\"?>\n<info><version>1.0</version>";
  if (!file.datetime.empty()) header += "<datetime>" + xml_escape(file.datetime) + "</datetime>";
  header += "</info>";
  put_chunk(out, Tag::file_header, bytes_of(header));
  for (const Stream& s : file.streams) {
    std::vector<std::uint8_t> c;
    put_le<std::uint32_t>(c, s.id);
    const std::string xml = stream_header_xml(s);
    c.insert(c.end(), xml.begin(), xml.end());
    put_chunk(out, Tag::stream_header, c);
  }

  double t0 = 0;
  bool any = false;
  for (const Stream& s : file.streams) {
    if (s.samples() && (!any || s.times_s.front() < t0)) t0 = s.times_s.front();
    any = any || s.samples();
  }
  const std::size_t n = file.streams.size();
  std::vector<std::size_t> next(n, 0);
  std::vector<std::vector<double>> offsets(n);
  std::vector<double> last_offset(n, 0);
  const auto window_of = [&](double t) { return static_cast<std::int64_t>(std::floor((t - t0) / options.chunk_seconds)); };
  std::int64_t window = 0;
  double next_boundary = t0 + options.boundary_seconds;
  while (any) {
    bool left = false;
    const double window_end = t0 + static_cast<double>(window + 1) * options.chunk_seconds;
    for (std::size_t i = 0; i < n; ++i) {
      const Stream& s = file.streams[i];
      std::size_t end = next[i];
      while (end < s.samples() && window_of(s.times_s[end]) <= window) ++end;
      if (end > next[i]) {
        if (offsets[i].empty() || s.times_s[next[i]] - last_offset[i] >= options.clock_offset_seconds) {
          put_clock_offset(out, s, s.times_s[next[i]], offsets[i]);
          last_offset[i] = s.times_s[next[i]];
        }
        put_samples(out, s, next[i], end);
        next[i] = end;
      }
      left = left || next[i] < s.samples();
    }
    if (window_end >= next_boundary) {
      put_chunk(out, Tag::boundary, std::span<const std::uint8_t>(kBoundaryUuid));
      next_boundary += options.boundary_seconds;
    }
    if (!left) break;
    ++window;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Stream& s = file.streams[i];
    if (s.samples() && s.times_s.back() > last_offset[i]) put_clock_offset(out, s, s.times_s.back(), offsets[i]);
    std::vector<std::uint8_t> c;
    put_le<std::uint32_t>(c, s.id);
    const std::string xml = stream_footer_xml(s, offsets[i]);
    c.insert(c.end(), xml.begin(), xml.end());
    put_chunk(out, Tag::stream_footer, c);
  }
  return out;
}

core::Status write_file(const std::string& path, const File& file, FileSystem& fs, const EncodeOptions& options) {
  auto bytes = encode(file, options);
  if (!bytes) return core::make_error(path + ": " + bytes.error().message, bytes.error().code);
  return write_file_atomically(fs, path, *bytes);
}

}  // namespace graspd::recorder::xdf
