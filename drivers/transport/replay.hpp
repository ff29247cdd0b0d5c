// ReplayTransport: a ByteTransport that plays a capture's device→host bytes back to a driver (offline decode,
// replay tests without a pty) and records what the driver writes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/replay_peer.hpp"
#include "drivers/transport/replay_timing.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// Contract:
// - read_some() returns the '<' chunks in order; a chunk larger than the buffer is delivered over several
//   reads; one read never spans two chunks. host_ns = options.host_base_ns + the chunk's capture time.
// - fast: every chunk is available at once. timed: chunk k becomes available at start + t_k / speed on the
//   clock (start = the first read); a read waits (via the sleeper) at most timeout_ns, else returns timeout.
// - After the last '<' chunk every read returns gone (the device "unplugs" at the end of the capture).
// - write_all() always succeeds and is recorded (writes()), stamped with the clock (relative to start) so a test
//   can compare them with the capture's '>' chunks (check_writes()). Unless options.gate_on_writes, '>' chunks do
//   not gate the '<' chunks (see ReplayOptions; or use ReplayPeer over a pty).
// - discard_input() drops the '<' chunks already due (fast: everything queued up to the next '>' in the capture,
//   mirroring bytes "in the kernel buffer" at that moment).
class ReplayTransport final : public ByteTransport {
 public:
  ReplayTransport(Capture capture, std::string name, ReplayOptions options = {},
                  const core::Clock& clock = core::MonotonicClock::instance(), Sleeper sleeper = thread_sleeper());
  // Loads a capture or raw byte file (load_capture_or_raw); name "replay:<path>".
  static core::Result<std::unique_ptr<ReplayTransport>> open_file(
      const std::string& path, ReplayOptions options = {},
      const core::Clock& clock = core::MonotonicClock::instance(), Sleeper sleeper = thread_sleeper());

  const std::string& name() const override { return name_; }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override;

  const Capture& capture() const { return capture_; }
  const std::vector<CaptureChunk>& writes() const { return writes_; }  // dir to_device, t_ns since start
  std::vector<std::uint8_t> written_bytes() const;                     // all writes concatenated
  bool at_end() const;
  // The driver's writes so far against the capture's '>' chunks, chunk by chunk as ReplayPeer does: matched
  // chunks, mismatches (line, byte offset), the first chunk not (fully) written as timed_out_chunk, and bytes
  // beyond the script as extra_bytes. chunks_total/chunks_done count '>' chunks only.
  ReplayReport check_writes() const;

 private:
  void skip_to_device_chunks();
  core::Nanos ensure_started();
  std::size_t bytes_required(std::size_t chunk) const;  // '>' bytes before chunk (gating)
  Capture capture_;
  std::string name_;
  ReplayOptions options_;
  const core::Clock& clock_;
  Sleeper sleeper_;
  std::size_t next_ = 0;       // index of the chunk being delivered
  std::size_t offset_ = 0;     // bytes of it already delivered
  bool started_ = false;
  core::Nanos start_ns_ = 0;
  std::vector<CaptureChunk> writes_;
  std::size_t written_total_ = 0;
  std::vector<std::size_t> required_;  // per chunk: host→device bytes before it in the capture
};

}  // namespace graspd::drivers::transport
