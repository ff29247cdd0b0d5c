// CyberGlove emulator: the glove's protocol state machine, pure (bytes in, bytes out, time as an argument), and a
// thin runner that serves it on a ByteTransport (a pty master for `graspctl emulate cyberglove --pty`).
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::cyberglove {

inline constexpr std::uint32_t kHardwareMask22 = 0x7FFF7F;  // slots 0..22 without slot 7
inline constexpr std::uint32_t kHardwareMask18 = 0x7BBB3F;  // the 18-sensor glove (no DIP sensors)
inline constexpr core::Nanos kScanNsPerSensor = 250'000;     // ~0.25 ms a sensor
inline constexpr core::Nanos kRestartNs = 1'750'000'000;     // Ctrl-R: reply after ~1.75 s
inline constexpr core::Nanos kWireNsPerByte = 86'806;        // 10 bits at 115200 baud

struct EmulatorConfig {
  int sensors = 22;             // 18 or 22 physical sensors
  bool right_hand = true;
  double rate_hz = 100.0;       // initial sample period (T); the driver normally sets its own
  bool hires = false;           // CyberGlove III: also answers the `1xx` USB commands
  bool plugged = true;          // false: ?G = 1, records carry `eg`
  std::uint32_t tick_start = 0; // timer value at start (to test the 32-bit wrap)
  // Raw values per physical sensor (wire order), one frame a sample, cycled; empty = built-in open-close cycle.
  std::vector<std::vector<std::uint16_t>> motion;
};

// Reads a JSON-lines motion file: one array of raw values per line (8-bit 1..255; hires 12-bit). Errors name
// the path and line.
core::Result<std::vector<std::vector<std::uint16_t>>> load_motion_file(const std::string& path, int sensors);

class GloveEmulator {
 public:
  explicit GloveEmulator(EmulatorConfig config, core::Nanos start_ns = 0);

  // Host bytes arriving at now_ns; replies are appended to `out`.
  void receive(std::span<const std::uint8_t> in, core::Nanos now_ns, std::vector<std::uint8_t>& out);
  // Emits what is due by now_ns (streamed records, the Ctrl-R reply).
  void advance(core::Nanos now_ns, std::vector<std::uint8_t>& out);
  // When advance() next has something to do (INT64_MAX when idle).
  core::Nanos next_due_ns() const;

  bool streaming() const { return mode_ != Mode::idle && mode_ != Mode::restarting; }
  RecordFormat format() const;         // what records look like now
  int reported_sensors() const;        // first N enabled sensors
  core::Nanos min_period_ns() const;   // scan + wire time of one record
  std::uint64_t records_sent() const { return records_sent_; }
  void set_plugged(bool plugged) { config_.plugged = plugged; }  // unplug / replug the glove from the box

 private:
  enum class Mode { idle, streaming, hires_streaming, restarting };
  std::size_t command_length(std::span<const std::uint8_t> pending) const;  // 0 = need more bytes
  void execute(std::span<const std::uint8_t> cmd, core::Nanos now_ns, std::vector<std::uint8_t>& out);
  void execute_query(std::uint8_t letter, std::vector<std::uint8_t>& out) const;
  void execute_hires(std::span<const std::uint8_t> cmd, core::Nanos now_ns, std::vector<std::uint8_t>& out);
  void execute_set(std::span<const std::uint8_t> cmd, std::vector<std::uint8_t>& out);
  void emit_record(char kind, core::Nanos now_ns, std::vector<std::uint8_t>& out);
  void emit_hires_record(core::Nanos now_ns, std::vector<std::uint8_t>& out);
  void reset_settings();
  std::uint16_t sensor_value(int physical, std::uint64_t frame) const;
  std::uint32_t ticks_at(core::Nanos now_ns) const;
  core::Nanos stream_period_ns() const;
  bool too_fast() const;

  EmulatorConfig config_;
  core::Nanos start_ns_ = 0;
  Mode mode_ = Mode::idle;
  std::vector<std::uint8_t> pending_;
  core::Nanos next_record_ns_ = 0;
  core::Nanos restart_done_ns_ = 0;
  std::uint64_t frame_ = 0;
  std::uint64_t records_sent_ = 0;
  // Settings (reset by Ctrl-R).
  std::uint16_t w1_ = 1152, w2_ = 1;
  bool filter_ = false, status_ = false, timestamp_ = false, light_ = false, usb_ = false;
  std::uint32_t hw_mask_ = kHardwareMask22, sw_mask_ = kHardwareMask22;
  int reported_ = 22;
  int multiplier_ = 3;  // hires: 30·m Hz
};

// Serves `emulator` on `link` until `stop` is set or the link is gone. Returns why it stopped.
core::Status run_emulator(transport::ByteTransport& link, GloveEmulator& emulator, const std::atomic<bool>& stop,
                          const core::Clock& clock = core::MonotonicClock::instance());

}  // namespace graspd::drivers::cyberglove
