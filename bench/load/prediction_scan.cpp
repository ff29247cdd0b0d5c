// The load tool's frame splitter and wire-format scan (see prediction_scan.hpp).
#include "prediction_scan.hpp"

#include <cstring>

namespace graspd::bench {

namespace {

// Reads a base-128 varint at p (< end); advances p. nullopt when it runs past end or past 10 bytes.
std::optional<std::uint64_t> varint(const std::uint8_t*& p, const std::uint8_t* end) {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 70 && p < end; shift += 7) {
    const std::uint8_t b = *p++;
    v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
    if ((b & 0x80) == 0) return v;
  }
  return std::nullopt;
}

// Skips one field of the given wire type; false when the bytes are broken.
bool skip(std::uint32_t wire, const std::uint8_t*& p, const std::uint8_t* end) {
  switch (wire) {
    case 0: return varint(p, end).has_value();
    case 1: if (end - p < 8) return false; p += 8; return true;
    case 5: if (end - p < 4) return false; p += 4; return true;
    case 2: {
      auto n = varint(p, end);
      if (!n || *n > static_cast<std::uint64_t>(end - p)) return false;
      p += *n;
      return true;
    }
    default: return false;
  }
}

bool scan_prediction(const std::uint8_t* p, const std::uint8_t* end, ScannedFrame& out) {
  while (p < end) {
    auto key = varint(p, end);
    if (!key) return false;
    const auto field = static_cast<std::uint32_t>(*key >> 3), wire = static_cast<std::uint32_t>(*key & 7);
    if ((field == 10 || field == 2 || field == 13 || field == 6 || field == 4) && wire == 0) {
      auto v = varint(p, end);
      if (!v) return false;
      if (field == 10) out.latency_ns = static_cast<std::int64_t>(*v);
      else if (field == 13) out.arrival_ns = static_cast<std::int64_t>(*v);
      else if (field == 6) out.fallback = *v != 0;
      else if (field == 4) out.zone = static_cast<std::uint32_t>(*v);
      else out.sequence = *v;
    } else if (!skip(wire, p, end)) {
      return false;
    }
  }
  return true;
}

}  // namespace

std::optional<ScannedFrame> scan_server_message(std::span<const std::uint8_t> body) {
  const std::uint8_t* p = body.data();
  const std::uint8_t* end = p + body.size();
  ScannedFrame out;
  while (p < end) {
    auto key = varint(p, end);
    if (!key) return std::nullopt;
    const auto field = static_cast<std::uint32_t>(*key >> 3), wire = static_cast<std::uint32_t>(*key & 7);
    if (field == 3 && wire == 2) {
      auto n = varint(p, end);
      if (!n || *n > static_cast<std::uint64_t>(end - p)) return std::nullopt;
      out.prediction = true;
      if (!scan_prediction(p, p + *n, out)) return std::nullopt;
      p += *n;
    } else if (!skip(wire, p, end)) {
      return std::nullopt;
    }
  }
  return out;
}

void FrameSplitter::feed(const std::uint8_t* data, std::size_t size) {
  if (read_ > 0 && read_ == buffer_.size()) {
    buffer_.clear();
    read_ = 0;
  } else if (read_ > (1u << 16)) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(read_));
    read_ = 0;
  }
  buffer_.insert(buffer_.end(), data, data + size);
}

std::optional<std::span<const std::uint8_t>> FrameSplitter::next(bool& bad) {
  bad = false;
  const std::uint8_t* start = buffer_.data() + read_;
  const std::uint8_t* end = buffer_.data() + buffer_.size();
  const std::uint8_t* p = start;
  auto n = varint(p, end);
  if (!n) {
    bad = (end - start) >= 10;
    return std::nullopt;
  }
  if (*n > static_cast<std::uint64_t>(end - p)) return std::nullopt;
  read_ += static_cast<std::size_t>(p - start) + static_cast<std::size_t>(*n);
  return std::span<const std::uint8_t>(p, static_cast<std::size_t>(*n));
}

}  // namespace graspd::bench
