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
  std::size_t sum = 0;
  for (const auto& c : capture_.chunks) {
    required_.push_back(sum);
    if (c.dir == Direction::to_device) sum += c.bytes.size();
  }
  skip_to_device_chunks();
}

std::size_t ReplayTransport::bytes_required(std::size_t chunk) const {
  return options_.gate_on_writes && chunk < required_.size() ? required_[chunk] : 0;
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
  if (offset_ == 0 && written_total_ < bytes_required(next_)) {
    if (timeout_ns > 0) sleeper_(timeout_ns);  // the device waits for its command
    r.status = IoStatus::timeout;
    return r;
  }
  if (options_.pacing == ReplayPacing::timed &&
      !wait_until_due(clock_, sleeper_, options_, start_ns_, chunk.t_ns, timeout_ns)) {
    r.status = IoStatus::timeout;
    return r;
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
  written_total_ += bytes.size();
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
    if (!due || written_total_ < bytes_required(next_)) break;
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

namespace graspd::drivers::transport {

ReplayReport ReplayTransport::check_writes() const {
  ReplayReport rep;
  for (const auto& c : capture_.chunks) rep.chunks_total += c.dir == Direction::to_device ? 1 : 0;
  const std::vector<std::uint8_t> got = written_bytes();
  std::size_t pos = 0;
  for (std::size_t i = 0; i < capture_.chunks.size(); ++i) {
    const CaptureChunk& c = capture_.chunks[i];
    if (c.dir != Direction::to_device) continue;
    if (pos + c.bytes.size() > got.size()) {
      rep.timed_out_chunk = i;
      rep.timed_out_line = c.line;
      rep.timed_out_got_hex = to_hex(std::span<const std::uint8_t>(got).subspan(pos));
      return rep;
    }
    const auto first = got.begin() + static_cast<std::ptrdiff_t>(pos);
    const auto diff = std::mismatch(c.bytes.begin(), c.bytes.end(), first);
    if (diff.first == c.bytes.end()) {
      ++rep.writes_matched;
    } else {
      rep.mismatches.push_back(ReplayMismatch{i, c.line, static_cast<std::size_t>(diff.first - c.bytes.begin()),
                                              to_hex(c.bytes),
                                              to_hex(std::span<const std::uint8_t>(got).subspan(pos, c.bytes.size()))});
    }
    ++rep.chunks_done;
    pos += c.bytes.size();
  }
  rep.extra_bytes.assign(got.begin() + static_cast<std::ptrdiff_t>(pos), got.end());
  return rep;
}

}  // namespace graspd::drivers::transport
