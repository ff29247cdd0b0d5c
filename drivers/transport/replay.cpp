// ReplayTransport: plays a capture's device→host chunks to a driver and records its writes (see replay.hpp).
#include "drivers/transport/replay.hpp"

#include <algorithm>
#include <cerrno>

namespace graspd::drivers::transport {

ReplayTransport::ReplayTransport(Capture capture, std::string name, ReplayOptions options, const core::Clock& clock,
                                 Sleeper sleeper)
    : capture_(std::move(capture)), name_(std::move(name)), options_(options), clock_(clock),
      sleeper_(std::move(sleeper)) {
  if (!(options_.speed > 0.0)) options_.speed = 1.0;
  skip_to_device_chunks();
}

core::Result<std::unique_ptr<ReplayTransport>> ReplayTransport::open_file(const std::string& path,
                                                                          ReplayOptions options,
                                                                          const core::Clock& clock, Sleeper sleeper) {
  auto cap = load_capture_or_raw(path);
  if (!cap) return cap.error();
  return std::make_unique<ReplayTransport>(std::move(cap.value()), "replay:" + path, options, clock,
                                           std::move(sleeper));
}

void ReplayTransport::skip_to_device_chunks() {
  while (next_ < capture_.chunks.size() && capture_.chunks[next_].dir != Direction::from_device) ++next_;
}

bool ReplayTransport::at_end() const { return next_ >= capture_.chunks.size(); }

core::Nanos ReplayTransport::ensure_started() {
  if (!started_) {
    started_ = true;
    start_ns_ = clock_.now_ns();
  }
  return start_ns_;
}

IoResult ReplayTransport::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  ensure_started();
  IoResult r;
  if (at_end()) {
    r.status = IoStatus::gone;
    r.message = name_ + ": end of capture";
    return r;
  }
  const CaptureChunk& chunk = capture_.chunks[next_];
  if (options_.pacing == ReplayPacing::timed) {
    const auto due = start_ns_ + static_cast<core::Nanos>(static_cast<double>(chunk.t_ns) / options_.speed);
    const core::Nanos wait = due - clock_.now_ns();
    if (wait > 0) {
      const core::Nanos budget = timeout_ns < 0 ? wait : std::min(wait, timeout_ns);
      if (budget > 0) sleeper_(budget);
      if (due > clock_.now_ns()) {
        r.status = IoStatus::timeout;
        return r;
      }
    }
  }
  const std::size_t n = std::min(into.size(), chunk.bytes.size() - offset_);
  std::copy_n(chunk.bytes.begin() + static_cast<std::ptrdiff_t>(offset_), n, into.begin());
  offset_ += n;
  r.bytes = n;
  r.host_ns = options_.host_base_ns + chunk.t_ns;
  if (offset_ >= chunk.bytes.size()) {
    offset_ = 0;
    ++next_;
    skip_to_device_chunks();
  }
  return r;
}

IoResult ReplayTransport::write_all(std::span<const std::uint8_t> bytes) {
  const core::Nanos start = ensure_started();
  CaptureChunk w;
  w.t_ns = clock_.now_ns() - start;
  w.dir = Direction::to_device;
  w.bytes.assign(bytes.begin(), bytes.end());
  writes_.push_back(std::move(w));
  IoResult r;
  r.bytes = bytes.size();
  return r;
}

void ReplayTransport::discard_input() {
  ensure_started();
  const core::Nanos now = clock_.now_ns();
  while (!at_end()) {
    const CaptureChunk& c = capture_.chunks[next_];
    const bool due = options_.pacing == ReplayPacing::fast ||
                     start_ns_ + static_cast<core::Nanos>(static_cast<double>(c.t_ns) / options_.speed) <= now;
    if (!due) break;
    offset_ = 0;
    ++next_;
    // Fast mode: what had "arrived" is everything up to the next host→device chunk.
    const bool hit_write = next_ < capture_.chunks.size() && capture_.chunks[next_].dir == Direction::to_device;
    skip_to_device_chunks();
    if (options_.pacing == ReplayPacing::fast && hit_write) break;
  }
}

std::vector<std::uint8_t> ReplayTransport::written_bytes() const {
  std::vector<std::uint8_t> out;
  for (const auto& w : writes_) out.insert(out.end(), w.bytes.begin(), w.bytes.end());
  return out;
}

}  // namespace graspd::drivers::transport
