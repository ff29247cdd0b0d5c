// Varint-delimited framing: encoder and the incremental, size-capped FrameDecoder.
#include "protocol/framing.hpp"

#include <fmt/format.h>

namespace graspd::protocol {
namespace {

enum class VarintStatus { complete, incomplete, bad };

struct Varint {
  VarintStatus status = VarintStatus::incomplete;
  std::uint64_t value = 0;
  std::size_t length = 0;
};

// Reads a base-128 varint from the front of `bytes`.
Varint read_varint(std::span<const std::uint8_t> bytes) {
  Varint v;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (i >= kMaxVarintBytes) {
      v.status = VarintStatus::bad;
      return v;
    }
    const std::uint64_t part = bytes[i] & 0x7fu;
    if (i == kMaxVarintBytes - 1 && part > 1) {  // the 10th byte holds only bit 63
      v.status = VarintStatus::bad;
      return v;
    }
    v.value |= part << (7 * i);
    if ((bytes[i] & 0x80u) == 0) {
      v.status = VarintStatus::complete;
      v.length = i + 1;
      return v;
    }
  }
  v.status = bytes.size() >= kMaxVarintBytes ? VarintStatus::bad : VarintStatus::incomplete;
  return v;
}

}  // namespace

void append_varint(std::uint64_t value, std::string& out) {
  while (value >= 0x80u) {
    out.push_back(static_cast<char>((value & 0x7fu) | 0x80u));
    value >>= 7;
  }
  out.push_back(static_cast<char>(value));
}

core::Status encode_frame(const google::protobuf::MessageLite& message, std::string& out, std::size_t max_bytes) {
  const std::size_t size = message.ByteSizeLong();
  if (size > max_bytes) {
    return core::make_error(
        fmt::format("encode {}: {} bytes is over the frame cap of {} bytes", message.GetTypeName(), size, max_bytes));
  }
  const std::size_t start = out.size();
  append_varint(size, out);
  const std::size_t body = out.size();
  out.resize(body + size);
  if (!message.SerializeToArray(out.data() + body, static_cast<int>(size))) {
    out.resize(start);
    return core::make_error(fmt::format("encode {}: serialisation failed", message.GetTypeName()));
  }
  return core::ok_status();
}

core::Result<std::string> encode_frame(const google::protobuf::MessageLite& message, std::size_t max_bytes) {
  std::string out;
  auto status = encode_frame(message, out, max_bytes);
  if (!status) return status.error();
  return out;
}

const char* to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::frame: return "frame";
    case DecodeStatus::need_more: return "need more bytes";
    case DecodeStatus::oversize: return "oversize length prefix";
    case DecodeStatus::bad_varint: return "bad varint length prefix";
    case DecodeStatus::parse_error: return "unparseable message";
  }
  return "unknown";
}

std::string DecodeResult::message() const {
  switch (status) {
    case DecodeStatus::oversize:
      return fmt::format("frame at byte {}: length prefix {} is over the cap", offset, frame_bytes);
    case DecodeStatus::bad_varint:
      return fmt::format("frame at byte {}: length prefix is not a valid varint", offset);
    case DecodeStatus::parse_error:
      return fmt::format("frame at byte {}: {} bytes do not parse as the envelope", offset, frame_bytes);
    case DecodeStatus::frame:
      return fmt::format("frame at byte {}: {} bytes", offset, frame_bytes);
    case DecodeStatus::need_more:
      break;
  }
  return fmt::format("at byte {}: need more bytes", offset);
}

void FrameDecoder::feed(std::span<const std::uint8_t> bytes) {
  if (failed_) return;  // nothing after a fatal frame error is meaningful
  compact();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

void FrameDecoder::compact() {
  if (read_ == 0) return;
  if (read_ == buffer_.size() || read_ > 64 * 1024) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(read_));
    read_ = 0;
  }
}

std::size_t FrameDecoder::pending_frame_bytes() const {
  const auto v = read_varint(std::span(buffer_).subspan(read_));
  return v.status == VarintStatus::complete ? static_cast<std::size_t>(v.value) : 0;
}

DecodeResult FrameDecoder::next(google::protobuf::MessageLite& out) {
  if (failed_) return failure_;
  DecodeResult r;
  r.offset = consumed_;
  const auto avail = std::span(buffer_).subspan(read_);
  const auto v = read_varint(avail);
  if (v.status == VarintStatus::incomplete) return r;
  if (v.status == VarintStatus::bad) {
    r.status = DecodeStatus::bad_varint;
  } else if (v.value > max_bytes_) {
    r.status = DecodeStatus::oversize;
    r.frame_bytes = static_cast<std::size_t>(v.value);
  }
  if (r.status != DecodeStatus::need_more) {
    failed_ = true;
    failure_ = r;
    return r;
  }
  r.frame_bytes = static_cast<std::size_t>(v.value);
  if (avail.size() < v.length + r.frame_bytes) return r;  // need_more
  const auto body = avail.subspan(v.length, r.frame_bytes);
  read_ += v.length + r.frame_bytes;
  consumed_ += v.length + r.frame_bytes;
  if (!out.ParseFromArray(body.data(), static_cast<int>(body.size()))) {
    r.status = DecodeStatus::parse_error;
    failed_ = true;
    failure_ = r;
    return r;
  }
  r.status = DecodeStatus::frame;
  return r;
}

}  // namespace graspd::protocol
