// A minimal scan of graspd.v1 frames for the load tool: split a subscriber's byte stream into varint-delimited
// frames and pull a Prediction's latency_ns out of the wire bytes without building the message, so the
// measuring client costs little per socket and does not itself delay the batches it times.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace graspd::bench {

// The fields the load tool reads from one ServerMessage frame.
struct ScannedFrame {
  bool prediction = false;          // ServerMessage.prediction (field 3) is set
  std::int64_t latency_ns = 0;      // Prediction.latency_ns (field 10)
  std::uint64_t sequence = 0;       // Prediction.sequence (field 2)
  bool fallback = false;            // Prediction.fallback (field 6)
  std::uint32_t zone = 0;           // Prediction.zone (field 4): graspd.v1.Zone, 1 far, 2 near, 3 inside
  std::int64_t arrival_ns = 0;      // Prediction.arrival_ns (field 13; 0 from protocol version 1 servers)
};

// Scans one ServerMessage body. nullopt when the bytes are not a valid wire-format message.
std::optional<ScannedFrame> scan_server_message(std::span<const std::uint8_t> body);

// Buffers one connection's bytes and yields whole frames (body spans valid until the next feed()).
class FrameSplitter {
 public:
  void feed(const std::uint8_t* data, std::size_t size);
  // The next whole frame's body, or nullopt when the buffer ends inside one. `bad` is set on a broken prefix.
  std::optional<std::span<const std::uint8_t>> next(bool& bad);

 private:
  std::vector<std::uint8_t> buffer_;
  std::size_t read_ = 0;
};

}  // namespace graspd::bench
