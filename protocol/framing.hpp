// Varint-delimited framing of graspd.v1 envelopes (SerializeDelimitedToZeroCopyStream's format), size-capped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <google/protobuf/message_lite.h>

#include "core/result.hpp"

namespace graspd::protocol {

inline constexpr std::size_t kMaxFrameBytes = 1u << 20;  // 1 MiB: the protocol's cap on one envelope
inline constexpr std::uint32_t kProtocolVersion = 3;     // graspd.proto's CHANGELOG
inline constexpr std::size_t kMaxVarintBytes = 10;

// Appends the varint encoding of `value` to `out`.
void append_varint(std::uint64_t value, std::string& out);

// Appends one frame (varint length, then the message) to `out`. Fails, appending nothing, when the message is
// larger than `max_bytes`.
core::Status encode_frame(const google::protobuf::MessageLite& message, std::string& out,
                          std::size_t max_bytes = kMaxFrameBytes);

// One frame as a string (for sending); empty Result error as encode_frame.
core::Result<std::string> encode_frame(const google::protobuf::MessageLite& message,
                                       std::size_t max_bytes = kMaxFrameBytes);

enum class DecodeStatus {
  frame,        // a frame was parsed into the message
  need_more,    // the buffered bytes end inside a length prefix or a body
  oversize,     // the length prefix says more than the cap; reported before any of the body is read
  bad_varint,   // the length prefix runs past 10 bytes or past 64 bits
  parse_error,  // the body is not a valid message of the expected type
};

const char* to_string(DecodeStatus status);

struct DecodeResult {
  DecodeStatus status = DecodeStatus::need_more;
  std::size_t frame_bytes = 0;    // frame / oversize / parse_error: the body length from the prefix
  std::uint64_t offset = 0;       // stream offset of the frame's first prefix byte
  std::string message() const;    // a sentence naming the status, the offset and the length
};

// Incremental decoder for a byte stream of frames. feed() bytes as they arrive, then call next() until it
// returns need_more. After oversize, bad_varint or parse_error the stream cannot be resynchronised: the
// decoder stays in that state (next() returns it again) and the connection should be closed.
class FrameDecoder {
 public:
  explicit FrameDecoder(std::size_t max_bytes = kMaxFrameBytes) : max_bytes_(max_bytes) {}

  void feed(std::span<const std::uint8_t> bytes);
  void feed(const void* data, std::size_t size) {
    feed(std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(data), size));
  }
  DecodeResult next(google::protobuf::MessageLite& out);

  std::size_t buffered() const { return buffer_.size() - read_; }  // bytes fed but not yet consumed
  bool mid_frame() const { return buffered() > 0; }                // EOF now would truncate a frame
  std::uint64_t consumed() const { return consumed_; }             // stream offset of the next frame
  std::size_t max_bytes() const { return max_bytes_; }
  // The body length of the frame being assembled, when its prefix is complete (for truncation messages).
  std::size_t pending_frame_bytes() const;

 private:
  void compact();

  std::size_t max_bytes_;
  std::vector<std::uint8_t> buffer_;
  std::size_t read_ = 0;
  std::uint64_t consumed_ = 0;
  bool failed_ = false;
  DecodeResult failure_;
};

}  // namespace graspd::protocol
