// The load tool's subscribers: N Unix-socket connections to graspd subscribed to predictions, read by one epoll
// thread that scans frames rather than parsing them; every prediction's latency is taken from the write of the
// glove record it answers to its receipt. The thread reads the sockets epoll reports ready with one read(2) each
// (Reader::read) or all of them in one io_uring call (Reader::io_uring).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "core/time.hpp"
#include "load_devices.hpp"
#include "prediction_scan.hpp"

namespace graspd::bench {

// One prediction received: the whole latency (record written -> received), split into the device path (written
// -> graspd read it; -1 when the server sends no arrival_ns), graspd's pipeline (read -> published: latency_ns)
// and what is left (fan-out, socket, this client), and which subscriber (connection order) got it.
struct LoadSample {
  core::Nanos total_ns = 0;
  core::Nanos device_ns = -1;
  core::Nanos daemon_ns = 0;
  std::uint32_t subscriber = 0;
};

enum class Reader { read, io_uring };

class LoadSubscribers {
 public:
  LoadSubscribers(const std::string& socket_path, std::size_t count, const LoadDevices& devices,
                  Reader reader = Reader::io_uring);
  ~LoadSubscribers();
  // Predictions received before count_from_ns (CLOCK_MONOTONIC) are read but not counted (warm-up).
  void start(core::Nanos count_from_ns = 0);
  void stop();
  // Latencies (ns) of the predictions received so far (call after stop()).
  const std::vector<core::Nanos>& latencies() const { return latencies_; }
  const std::vector<LoadSample>& samples() const { return samples_; }
  std::size_t count() const { return fds_.size(); }
  std::uint64_t malformed() const { return malformed_; }
  std::uint64_t fallbacks() const { return fallbacks_; }  // predictions with fallback set (the matcher's slower paths)
  std::uint64_t predictions() const { return predictions_.load(); }
  // Predictions per graspd.v1.Zone (0 unspecified, 1 far, 2 near, 3 inside; anything else counts as 0).
  const std::array<std::uint64_t, 4>& zones() const { return zones_; }
  std::uint64_t unmatched() const { return unmatched_; }
  std::uint64_t closed() const { return closed_; }
  std::uint64_t reads() const { return reads_; }                // sockets read
  std::uint64_t read_calls() const { return read_calls_; }      // system calls that read them


 private:
  void run();
  // Takes one socket's bytes, received at `received`; false when the peer closed or the read failed.
  bool consume(std::size_t i, const std::uint8_t* data, long got, core::Nanos received);
  const LoadDevices& devices_;
  Reader reader_;
  std::vector<int> fds_;
  int epoll_ = -1;
  std::atomic<bool> stop_{false};
  core::Nanos count_from_ns_ = 0;
  std::atomic<std::uint64_t> predictions_{0};
  std::uint64_t unmatched_ = 0, closed_ = 0, malformed_ = 0, fallbacks_ = 0, reads_ = 0, read_calls_ = 0;
  std::vector<FrameSplitter> splitters_;
  std::array<std::uint64_t, 4> zones_{};
  std::vector<core::Nanos> latencies_;
  std::vector<LoadSample> samples_;
  std::thread thread_;
};

}  // namespace graspd::bench
