// The load tool's devices: a CyberGlove (the emulator's full command protocol) and a Gypsy (serial frames at
// 120 Hz) on two ptys that this tool writes itself, playing a LoadMotion, noting when every glove record was
// written.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/time.hpp"
#include "drivers/transport/pty.hpp"
#include "load_motion.hpp"

namespace graspd::bench {

class LoadDevices {
 public:
  explicit LoadDevices(std::unique_ptr<LoadMotion> motion);  // opens the ptys (throws on failure)
  ~LoadDevices();
  const std::string& glove_path() const { return glove_->slave_path(); }
  const std::string& exo_path() const { return exo_->slave_path(); }
  const LoadMotion& motion() const { return *motion_; }
  void start();
  void stop();
  // Host time (CLOCK_MONOTONIC) of the write(2) of the last glove record that began at or before t_ns (taken
  // just before the call, which takes microseconds); 0 if none.
  core::Nanos record_written_before(core::Nanos t_ns) const;
  std::uint64_t glove_records() const;
  std::uint64_t exo_frames() const { return exo_frames_.load(); }
  // Data records whose hand the motion could not write (sent with the emulator's own values); 0 when it sets none.
  std::uint64_t hand_failures() const { return hand_failures_.load(); }

 private:
  void run();
  std::size_t emit_glove(drivers::cyberglove::GloveEmulator& glove, core::Nanos t0, core::Nanos now,
                         std::vector<std::uint8_t>& out);
  std::unique_ptr<LoadMotion> motion_;
  std::unique_ptr<drivers::transport::PtyPair> glove_, exo_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> exo_frames_{0};
  std::atomic<std::uint64_t> hand_failures_{0};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<core::Nanos> record_written_ns_;  // ascending
};

}  // namespace graspd::bench
