// StartupCapture: the latest whole start-up exchange per device (the rules: startup_capture.hpp).
#include "recorder/startup_capture.hpp"

namespace graspd::recorder {

StartupCapture::Device* StartupCapture::find(v1::ClipDevice device) {
  const auto d = static_cast<std::size_t>(device);
  if (device == v1::CLIP_DEVICE_UNSPECIFIED || d >= devices_.size()) return nullptr;
  return &devices_[d];
}

const StartupCapture::Device* StartupCapture::find(v1::ClipDevice device) const {
  return const_cast<StartupCapture*>(this)->find(device);
}

void StartupCapture::on_raw(const v1::RawChunk& raw) {
  Device* d = find(raw.device());
  if (!d || d->live) return;
  if (!d->pending) {
    if (raw.direction() != v1::RAW_DIRECTION_TO_DEVICE) return;  // nothing asked yet: leftovers, not an answer
    d->pending.emplace();
    d->pending->device = raw.device();
    d->pending_cost = 0;
  }
  StartupExchange& ex = *d->pending;
  const std::size_t cost = raw.data().size() + kChunkCostBytes;
  if (ex.dropped_chunks > 0 || d->pending_cost + cost > options_.max_bytes) {
    ++ex.dropped_chunks;  // once cut, always cut: the kept part stays a prefix of the exchange
    ex.dropped_bytes += raw.data().size();
    return;
  }
  d->pending_cost += cost;
  ex.bytes += raw.data().size();
  ex.chunks.push_back(raw);
}

void StartupCapture::on_device_state(v1::ClipDevice device, bool live, core::Nanos now_ns) {
  Device* d = find(device);
  if (!d) return;
  if (live && !d->live && d->pending) {
    d->pending->live_ns = now_ns;
    d->kept = std::move(d->pending);
  }
  d->pending.reset();
  d->pending_cost = 0;
  d->live = live;
}

const std::optional<StartupExchange>& StartupCapture::latest(v1::ClipDevice device) const {
  static const std::optional<StartupExchange> none;
  const Device* d = find(device);
  return d ? d->kept : none;
}

bool StartupCapture::in_progress(v1::ClipDevice device) const {
  const Device* d = find(device);
  return d && d->pending.has_value();
}

bool StartupCapture::live(v1::ClipDevice device) const {
  const Device* d = find(device);
  return d && d->live;
}

v1::ClipStartup startup_summary(const StartupExchange& ex) {
  v1::ClipStartup s;
  s.set_device(ex.device);
  s.set_chunks(static_cast<std::uint32_t>(ex.chunks.size()));
  s.set_bytes(ex.bytes);
  s.set_first_ns(ex.first_ns());
  s.set_live_ns(ex.live_ns);
  s.set_dropped_chunks(ex.dropped_chunks);
  s.set_dropped_bytes(ex.dropped_bytes);
  return s;
}

}  // namespace graspd::recorder
