// ReplayPeer: the device side of a replay regression test (as gpsd's fake.py): plays a capture script over a
// transport (the pty master) against a live driver — it writes the '<' chunks and checks the driver's writes
// against the '>' chunks, then hangs up.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/time.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/replay_timing.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

struct ReplayPeerOptions {
  ReplayPacing pacing = ReplayPacing::fast;  // timed: wait the capture's delta before each '<' chunk
  double speed = 1.0;                         // timed: scale (2.0 = twice as fast)
  // How long to wait for the driver to write each expected '>' chunk. Must exceed the driver's longest silence
  // before a retry (a capture with retries holds several identical '>' lines with no '<' between them).
  core::Nanos expect_timeout_ns = 5 * core::kNsPerSec;
  // After the script, how long to collect writes the capture does not have (reported as extra_bytes).
  core::Nanos drain_ns = 0;
  bool close_at_end = true;  // at the end call the close hook (set_close_hook), e.g. PtyPair::close()
};

struct ReplayMismatch {
  std::size_t chunk = 0;        // index into Capture::chunks
  int line = 0;                 // the chunk's line in the capture file
  std::size_t byte_offset = 0;  // first differing byte within the chunk
  std::string expected_hex;     // the whole expected chunk
  std::string got_hex;          // what the driver wrote in its place
};

struct ReplayReport {
  std::size_t chunks_total = 0;
  std::size_t chunks_done = 0;      // chunks played or matched (mismatched ones count as done)
  std::size_t writes_matched = 0;   // '>' chunks that matched exactly
  std::vector<ReplayMismatch> mismatches;
  std::optional<std::size_t> timed_out_chunk;  // the '>' chunk the driver never wrote (run stopped there)
  int timed_out_line = 0;
  std::string timed_out_got_hex;               // partial bytes received for it
  std::vector<std::uint8_t> extra_bytes;       // driver writes after the script (within drain_ns)
  std::string transport_error;                 // a write/read failure on the peer's transport, if any
  bool stopped = false;                        // request_stop() ended the run

  bool ok() const {
    return mismatches.empty() && !timed_out_chunk && extra_bytes.empty() && transport_error.empty() && !stopped;
  }
  // Multi-line, human-readable: one line per problem naming the capture line and byte offset.
  std::string summary() const;
};

// Runs a script over `link`. Typical use: a thread runs peer.run() on a PtyPair while the test runs the driver
// on the slave path; at the end the close hook hangs up and the driver sees gone.
class ReplayPeer {
 public:
  using CloseHook = std::function<void()>;
  ReplayPeer(ByteTransport& link, Capture script, ReplayPeerOptions options = {},
             const core::Clock& clock = core::MonotonicClock::instance(), Sleeper sleeper = thread_sleeper());
  // What "hang up" means for this link; called at the end when close_at_end. For a pty use
  // [&]{ pty.close_when_drained(); } so the driver reads the last chunks before it sees gone.
  void set_close_hook(CloseHook hook) { close_hook_ = std::move(hook); }
  // Blocking. Plays the script in order and returns the report.
  ReplayReport run();
  // From another thread: makes run() stop at its next wait (within ~10 ms).
  void request_stop() { stop_.store(true); }

 private:
  bool expect_chunk(std::size_t index, ReplayReport& report);
  bool play_chunk(std::size_t index, ReplayReport& report);
  void wait_delta(std::size_t index);
  void drain(ReplayReport& report);
  ByteTransport& link_;
  Capture script_;
  ReplayPeerOptions options_;
  const core::Clock& clock_;
  Sleeper sleeper_;
  CloseHook close_hook_;
  std::vector<std::uint8_t> pending_;  // driver bytes received and not yet matched
  std::atomic<bool> stop_{false};
};

}  // namespace graspd::drivers::transport
