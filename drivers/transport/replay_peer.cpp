// ReplayPeer: plays a capture script against a live driver, checking its writes (see replay_peer.hpp).
#include "drivers/transport/replay_peer.hpp"

#include <algorithm>
#include <array>

namespace graspd::drivers::transport {
namespace {

constexpr core::Nanos kSliceNs = 10 * core::kNsPerMs;  // how often waits look at request_stop()

}  // namespace

std::string ReplayReport::summary() const {
  std::string out = "replay: " + std::to_string(chunks_done) + "/" + std::to_string(chunks_total) +
                    " chunks, " + std::to_string(writes_matched) + " writes matched\n";
  for (const auto& m : mismatches) {
    out += "  line " + std::to_string(m.line) + " (chunk " + std::to_string(m.chunk) + "): driver wrote " +
           (m.got_hex.empty() ? "nothing" : m.got_hex) + ", expected " + m.expected_hex + " (first difference at byte " +
           std::to_string(m.byte_offset) + ")\n";
  }
  if (timed_out_chunk) {
    out += "  line " + std::to_string(timed_out_line) + " (chunk " + std::to_string(*timed_out_chunk) +
           "): timed out waiting for the driver's write" +
           (timed_out_got_hex.empty() ? std::string() : "; got only " + timed_out_got_hex) + "\n";
  }
  if (!extra_bytes.empty()) out += "  driver wrote after the script: " + to_hex(extra_bytes) + "\n";
  if (!transport_error.empty()) out += "  transport: " + transport_error + "\n";
  if (stopped) out += "  stopped on request\n";
  return out;
}

ReplayPeer::ReplayPeer(ByteTransport& link, Capture script, ReplayPeerOptions options, const core::Clock& clock,
                       Sleeper sleeper)
    : link_(link), script_(std::move(script)), options_(options), clock_(clock), sleeper_(std::move(sleeper)) {
  if (!(options_.speed > 0.0)) options_.speed = 1.0;
}

ReplayReport ReplayPeer::run() {
  ReplayReport report;
  report.chunks_total = script_.chunks.size();
  for (std::size_t i = 0; i < script_.chunks.size(); ++i) {
    if (stop_.load()) {
      report.stopped = true;
      break;
    }
    const bool to_device = script_.chunks[i].dir == Direction::to_device;
    const bool went_on = to_device ? expect_chunk(i, report) : play_chunk(i, report);
    if (!went_on) break;
    ++report.chunks_done;
  }
  if (report.chunks_done == report.chunks_total) drain(report);
  if (options_.close_at_end && close_hook_) close_hook_();
  return report;
}

bool ReplayPeer::expect_chunk(std::size_t index, ReplayReport& report) {
  const CaptureChunk& chunk = script_.chunks[index];
  const std::size_t need = chunk.bytes.size();
  const core::Nanos deadline = clock_.now_ns() + options_.expect_timeout_ns;
  std::array<std::uint8_t, 512> buf{};
  while (pending_.size() < need) {
    const core::Nanos left = deadline - clock_.now_ns();
    if (left <= 0 || stop_.load()) {
      report.stopped = stop_.load();
      if (!report.stopped) {
        report.timed_out_chunk = index;
        report.timed_out_line = chunk.line;
        report.timed_out_got_hex = to_hex(pending_);
      }
      return false;
    }
    const IoResult r = link_.read_some(buf, std::min(left, kSliceNs));
    if (r.status == IoStatus::ok) {
      pending_.insert(pending_.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    } else if (r.status != IoStatus::timeout) {
      report.transport_error = r.message.empty() ? std::string("read failed: ") + to_string(r.status) : r.message;
      return false;
    }
  }
  const auto first = pending_.begin();
  const auto last = first + static_cast<std::ptrdiff_t>(need);
  const auto diff = std::mismatch(first, last, chunk.bytes.begin());
  if (diff.first == last) {
    ++report.writes_matched;
  } else {
    ReplayMismatch m;
    m.chunk = index;
    m.line = chunk.line;
    m.byte_offset = static_cast<std::size_t>(diff.first - first);
    m.expected_hex = to_hex(chunk.bytes);
    m.got_hex = to_hex(std::span<const std::uint8_t>(pending_.data(), need));
    report.mismatches.push_back(std::move(m));
  }
  pending_.erase(first, last);
  return true;
}

void ReplayPeer::wait_delta(std::size_t index) {
  if (options_.pacing != ReplayPacing::timed || index == 0) return;
  const core::Nanos delta = script_.chunks[index].t_ns - script_.chunks[index - 1].t_ns;
  core::Nanos left = static_cast<core::Nanos>(static_cast<double>(delta) / options_.speed);
  while (left > 0 && !stop_.load()) {
    const core::Nanos step = std::min(left, kSliceNs);
    sleeper_(step);
    left -= step;
  }
}

bool ReplayPeer::play_chunk(std::size_t index, ReplayReport& report) {
  wait_delta(index);
  const IoResult r = link_.write_all(script_.chunks[index].bytes);
  if (r.status != IoStatus::ok) {
    report.transport_error = "line " + std::to_string(script_.chunks[index].line) + ": " +
                             (r.message.empty() ? std::string("write failed") : r.message);
    return false;
  }
  return true;
}

void ReplayPeer::drain(ReplayReport& report) {
  report.extra_bytes = pending_;
  pending_.clear();
  if (options_.drain_ns <= 0) return;
  const core::Nanos deadline = clock_.now_ns() + options_.drain_ns;
  std::array<std::uint8_t, 512> buf{};
  for (core::Nanos left = options_.drain_ns; left > 0 && !stop_.load(); left = deadline - clock_.now_ns()) {
    const IoResult r = link_.read_some(buf, std::min(left, kSliceNs));
    if (r.status == IoStatus::ok) {
      report.extra_bytes.insert(report.extra_bytes.end(), buf.begin(),
                                buf.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    } else if (r.status != IoStatus::timeout) {
      break;
    }
  }
}

}  // namespace graspd::drivers::transport
