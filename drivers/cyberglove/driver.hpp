// CyberGlove driver: the glove's life over any ByteTransport — start-up sequence that survives a glove left
// streaming, configuration, streaming samples with host and device time, silence / loss detection with bounded
// reconnects, and health counters. Every failure names the port, the step, and the bytes sent and received.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/sample.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::cyberglove {

// Timeouts, each justified by the protocol page (docs/device-cyberglove.md).
struct DriverConfig {
  double rate_hz = 100.0;             // T: the usual rate; ~120 Hz is the practical maximum
  bool timestamp = true;              // D 1
  bool status = true;                 // U 1
  std::optional<bool> filter;         // F b, sent only when set
  bool hires = false;                 // CyberGlove III: `1eu`, `1S`, 61-byte records
  int hires_multiplier = 3;           // the glove's `1m` setting (not sent; 3 = 90 Hz, the usual): the time
                                      // code's sub-frame is 1/(30·m) s
  core::Nanos stop_settle_ns = 50 * core::kNsPerMs;   // after 0x03: records in flight still arrive
  core::Nanos reply_timeout_ns = 250 * core::kNsPerMs;  // a reply takes < 1 ms on the wire; USB bridges add ~16 ms
  int status_attempts = 3;            // `?G` tries before Ctrl-R, and again after it
  core::Nanos restart_timeout_ns = 2500 * core::kNsPerMs;  // Ctrl-R answers after ~1.75 s
  int silence_periods = 5;            // no record for this many periods = silence
  core::Nanos min_silence_ns = 100 * core::kNsPerMs;
  core::Nanos backoff_initial_ns = 200 * core::kNsPerMs;
  core::Nanos backoff_max_ns = 5 * core::kNsPerSec;
  int max_reconnect_attempts = 5;     // consecutive failed attempts before next_sample() fails; 0 = no reconnects
  // How the driver waits between reconnect attempts (tests advance a FakeClock instead).
  std::function<void(core::Nanos)> sleep;
};

// What the glove told the driver at start-up.
struct GloveInfo {
  int sensors_in_glove = 0;  // ?S
  int reported = 0;          // ?N
  bool right_hand = true;    // ?R
  std::uint16_t w1 = 0, w2 = 0;
  RecordFormat format;       // what the records look like while streaming
  core::Nanos period_ns = 0;
};

struct GloveSample {
  core::Nanos host_ns = 0;                  // arrival (the read that completed the record)
  std::optional<std::uint32_t> ticks;
  std::optional<core::Nanos> device_ns;     // unwrapped ticks in ns, or the hi-res time code (timecode.hpp);
                                            // fusion::StreamClock maps it onto the host clock
  Record record;

  core::GloveSample core() const { return to_core_sample(record, host_ns, device_ns); }  // what fusion takes
};

struct DriverHealth {
  std::uint64_t records = 0;
  double rate_hz = 0.0;          // over the last second or more
  std::uint64_t resyncs = 0;
  std::uint64_t bad_records = 0;
  std::uint64_t discarded_bytes = 0;
  std::uint64_t errors = 0;      // records with an error pair and error replies while streaming
  std::uint64_t reconnects = 0;  // successful reconnects
  std::uint64_t silences = 0;    // silence detections
};

// Opens (or re-opens) the transport; called at start() and at every reconnect.
using TransportOpener = std::function<core::Result<std::unique_ptr<transport::ByteTransport>>()>;

class Driver {
 public:
  Driver(TransportOpener opener, DriverConfig config, const core::Clock& clock = core::MonotonicClock::instance());

  // Opens the port and runs the start-up sequence; the glove is streaming when this succeeds.
  core::Status start();
  // The next record, waiting at most timeout_ns. nullopt = none yet (timeout). On silence or a vanished device it
  // reconnects (with backoff) inside the call; fails when reconnecting gives up.
  core::Result<std::optional<GloveSample>> next_sample(core::Nanos timeout_ns);
  // Stops streaming (0x03) and closes the port.
  void stop();

  const GloveInfo& info() const { return info_; }
  const DriverHealth& health() const { return health_; }
  const DecoderCounters& decoder_counters() const { return decoder_.counters(); }
  const std::string& port() const { return port_name_; }
  bool streaming() const { return streaming_; }

 private:
  friend class Handshake;
  core::Status open_and_configure();
  core::Status reconnect(const std::string& why);
  // A message of this driver without its "cyberglove PORT: " (or "cyberglove ") start, for quoting it in another.
  std::string without_own_prefix(const std::string& message) const;
  std::optional<GloveSample> take_record(const Record& r, core::Nanos host_ns);
  void update_rate(core::Nanos now_ns);
  void sync_counters();
  core::Nanos silence_ns() const;
  // Feeds buffered input to the decoder, reading more until an event or the deadline. ok: `ev` holds the event;
  // otherwise the read's timeout / gone / error.
  transport::IoResult pump(core::Nanos deadline_ns, Event& ev);
  void clear_input() { in_pos_ = in_len_ = 0; }

  TransportOpener opener_;
  DriverConfig config_;
  const core::Clock& clock_;
  std::unique_ptr<transport::ByteTransport> link_;
  std::string port_name_ = "cyberglove";
  Decoder decoder_;
  GloveInfo info_;
  DriverHealth health_;
  RecordClock record_clock_;  // device time of the current stream (made anew at every open)
  bool streaming_ = false;
  std::vector<std::uint8_t> in_;
  std::size_t in_pos_ = 0, in_len_ = 0;
  core::Nanos in_host_ns_ = 0;
  std::vector<std::uint8_t>* tap_ = nullptr;  // during the handshake: a copy of every byte read (for messages)
  core::Nanos last_record_ns_ = 0;
  core::Nanos rate_window_start_ns_ = 0;
  std::uint64_t rate_window_records_ = 0;
};

// A ByteTransport that forwards to one owned elsewhere (tests, and callers that keep the port themselves).
class BorrowedTransport final : public transport::ByteTransport {
 public:
  explicit BorrowedTransport(transport::ByteTransport& inner) : inner_(inner) {}
  const std::string& name() const override { return inner_.name(); }
  transport::IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override {
    return inner_.read_some(into, timeout_ns);
  }
  transport::IoResult write_all(std::span<const std::uint8_t> bytes) override { return inner_.write_all(bytes); }
  void discard_input() override { inner_.discard_input(); }
  int native_handle() const override { return inner_.native_handle(); }

 private:
  transport::ByteTransport& inner_;
};

}  // namespace graspd::drivers::cyberglove
