// The Gypsy exoskeleton driver: reads the continuously streaming suit over serial (ByteTransport) or CAN
// (CanTransport), turns frames into core::ExoSample (host arrival ns, frame counter, device time), detects
// silence and a vanished device, reconnects with backoff, and keeps health counters. Nothing is sent to the suit.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "core/result.hpp"
#include "core/samples.hpp"
#include "core/time.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/sample.hpp"
#include "drivers/gypsy/silence_log.hpp"
#include "drivers/transport/replay_timing.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::gypsy {

// Timeouts, together (cf. gpsd): each is a multiple of the 120 Hz frame period (8.3 ms) so that ordinary jitter
// of a USB-serial adapter (it batches bytes for up to 16 ms) never trips them.
struct DriverConfig {
  int nominal_rate_hz = 120;                         // device time = unwrapped counter × 1 s / rate
  core::Nanos read_timeout_ns = 20 * core::kNsPerMs;  // one poll slice; bounds how late poll_once returns
  // No frame for this long: the link is reported silent (the suit is off or unplugged from its adapter; the
  // adapter itself is still there). 30 frame periods.
  core::Nanos silence_ns = 250 * core::kNsPerMs;
  // Silent for this long: close and reopen the port (some adapters only recover from a re-open).
  core::Nanos reopen_after_silence_ns = 2 * core::kNsPerSec;
  // Reopen attempts after gone / a failed open: first after backoff_initial_ns, doubling up to backoff_max_ns,
  // back to the initial value after the first good frame.
  core::Nanos backoff_initial_ns = 100 * core::kNsPerMs;
  core::Nanos backoff_max_ns = 5 * core::kNsPerSec;
  // Serial: throw away bytes queued before the open (their arrival time is unknown, and a pty or adapter FIFO can
  // hold seconds of stale frames that would all get the same host time).
  bool flush_on_open = true;
  CanConfig can;                                      // CAN only: base id and channel count
};

enum class LinkState {
  closed,     // not open yet, or waiting for the next reopen attempt
  opened,     // open, no frame yet
  streaming,  // frames arriving
  silent,     // open, but no frame for silence_ns
};
const char* to_string(LinkState s);

// Per-device health, as the glove driver reports it.
struct Health {
  std::string device;             // the port path or CAN interface (every message names it)
  LinkState state = LinkState::closed;
  std::uint64_t frames = 0;           // good frames delivered
  double rate_hz = 0.0;               // frames per second over the last full second of host time
  std::uint64_t resyncs = 0;          // serial: times sync was lost; CAN: frames dropped (same as bad_frames)
  std::uint64_t discarded_bytes = 0;  // bytes (CAN: data bytes of our frames) that made no good frame
  std::uint64_t bad_frames = 0;       // serial: CRC / version / count / truncated; CAN: incomplete or conflicting
  std::uint64_t gaps = 0;             // frame-counter discontinuities
  std::uint64_t lost_frames = 0;      // frames missing according to the counter
  std::uint64_t reconnects = 0;       // successful re-opens after a loss (gone, error or long silence)
  std::uint64_t silences = 0;         // times the link went silent
  std::uint64_t silences_since_frame = 0;  // of which since the last frame (0 while frames arrive)
  std::uint64_t open_failures = 0;
  core::Nanos last_frame_ns = 0;      // host time of the last frame (0 = none yet)
  std::string last_error;             // the last failure, naming the device and the step
};

using SampleSink = std::function<void(const core::ExoSample& sample)>;
using ByteOpener = std::function<core::Result<std::unique_ptr<transport::ByteTransport>>()>;
using CanOpener = std::function<core::Result<std::unique_ptr<transport::CanTransport>>()>;

// What a driver reads through: one open connection, decoding as it reads (serial_link.cpp / can_link.cpp).
class Link {
 public:
  using OnFrame = std::function<void(const Frame& frame, std::uint32_t lost_before, core::Nanos host_ns)>;
  virtual ~Link() = default;
  virtual core::Status open() = 0;
  // One read of at most timeout_ns; frames completed by it go to on_frame. Returns the read's status.
  virtual transport::IoResult read(core::Nanos timeout_ns, const OnFrame& on_frame) = 0;
  // Closes the connection; bytes or groups still buffered are counted as discarded.
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  // The transport's name (port path or CAN interface) while open, else the last one opened; "" before that.
  virtual std::string port() const = 0;
  virtual void fill(Health& h) const = 0;  // codec counters into h
};

std::unique_ptr<Link> make_serial_link(ByteOpener opener, bool flush_on_open = true);
std::unique_ptr<Link> make_can_link(CanOpener opener, CanConfig config);

// What it logs: a failed open and a loss (gone, read error) at warn; a port that is open but gets no frames once at
// warn with how long, then only after 2, 4, 8 ... silences in a row (at least every 5 min, SilenceLog), the reopens
// between them at debug, and the first frame after them once at info. The health counters count every one.
class Driver {
 public:
  // `device` names the port or interface in messages and health. The sleeper waits while no link is open (tests
  // pass one that advances a FakeClock).
  Driver(std::string device, std::unique_ptr<Link> link, DriverConfig config,
         const core::Clock& clock = core::MonotonicClock::instance(),
         transport::Sleeper sleeper = transport::thread_sleeper());
  static std::unique_ptr<Driver> serial(std::string device, ByteOpener opener, DriverConfig config = {},
                                        const core::Clock& clock = core::MonotonicClock::instance(),
                                        transport::Sleeper sleeper = transport::thread_sleeper());
  static std::unique_ptr<Driver> can(std::string device, CanOpener opener, DriverConfig config = {},
                                     const core::Clock& clock = core::MonotonicClock::instance(),
                                     transport::Sleeper sleeper = transport::thread_sleeper());
  ~Driver();

  // One step: opens the link if a (re)open is due, else does one read of at most read_timeout_ns and delivers
  // the samples it completes; checks silence. Returns within about read_timeout_ns of clock time.
  void poll_once(const SampleSink& sink);
  // poll_once until `budget_ns` of clock time has passed.
  void run_for(core::Nanos budget_ns, const SampleSink& sink);
  // Closes the link (counting what it still buffered) — end of a session or of a replay.
  void close();

  const Health& health() const;

 private:
  std::string who() const;  // "gypsy DEVICE (PORT)" for messages, the port only when it is not the device's name
  void try_open();
  void on_loss(const std::string& why, bool silence = false);
  void schedule_reopen(core::Nanos now_ns);
  void check_silence(core::Nanos now_ns);
  void deliver(const Frame& f, std::uint32_t lost_before, core::Nanos host_ns, const SampleSink& sink);
  void update_rate(core::Nanos host_ns);

  std::unique_ptr<Link> link_;
  DriverConfig config_;
  const core::Clock& clock_;
  transport::Sleeper sleeper_;
  mutable Health health_;
  FrameClock frame_clock_;            // frames → samples (the counter unwrapped across reopens)
  SilenceLog silence_log_;            // what is logged while the port is open but no frames come
  core::Nanos next_open_ns_ = 0;
  core::Nanos backoff_ns_ = 0;
  core::Nanos last_activity_ns_ = 0;  // last frame, or the open
  bool lost_since_open_ = false;      // the next successful open is a reconnect
  core::Nanos rate_window_start_ns_ = -1;
  std::uint64_t rate_window_frames_ = 0;
};

}  // namespace graspd::drivers::gypsy
