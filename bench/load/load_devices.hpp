// The load tool's devices: a CyberGlove (the emulator's full command protocol) and a Gypsy (serial frames at
// 120 Hz) on two ptys that this tool writes itself, noting when every glove record was written.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/time.hpp"
#include "drivers/transport/pty.hpp"

namespace graspd::bench {

class LoadDevices {
 public:
  LoadDevices();  // opens the ptys (throws on failure)
  ~LoadDevices();
  const std::string& glove_path() const { return glove_->slave_path(); }
  const std::string& exo_path() const { return exo_->slave_path(); }
  void start();
  void stop();
  // Host time (CLOCK_MONOTONIC) of the write(2) of the last glove record that began at or before t_ns (taken
  // just before the call, which takes microseconds); 0 if none.
  core::Nanos record_written_before(core::Nanos t_ns) const;
  std::uint64_t glove_records() const;
  std::uint64_t exo_frames() const { return exo_frames_.load(); }

 private:
  void run();
  std::unique_ptr<drivers::transport::PtyPair> glove_, exo_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> exo_frames_{0};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<core::Nanos> record_written_ns_;  // ascending
};

}  // namespace graspd::bench
