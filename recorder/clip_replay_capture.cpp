// A clip's raw chunks of one device as a capture file or candump log (see clip_replay_capture.hpp).
#include "recorder/clip_replay_capture.hpp"

#include <algorithm>
#include <map>

#include "drivers/transport/candump.hpp"
#include "drivers/transport/capture.hpp"
#include "recorder/clip_reader.hpp"

namespace graspd::recorder {
namespace {

namespace tp = drivers::transport;

tp::CaptureHeader capture_header(const ClipContents& clip, v1::ClipDevice device, core::Nanos origin_ns) {
  tp::CaptureHeader h;
  h.set("device", std::string(device_name(device)));
  if (clip.header) {
    for (const v1::ClipDeviceInfo& d : clip.header->devices()) {
      if (d.device() != device) continue;
      if (!d.port().empty()) h.set("port", d.port());
      if (!d.transport().empty()) h.set("transport", d.transport());
      const std::map<std::string, std::string> sorted(d.options().begin(), d.options().end());
      for (const auto& [k, v] : sorted) h.set(k, v);
    }
    h.set("clip", clip.header->clip_name());
  }
  h.set("host_start_ns", std::to_string(origin_ns));
  return h;
}

std::string candump_text(const ClipContents& clip, v1::ClipDevice device, std::size_t& chunks) {
  std::string text;
  for (const OffsetRaw& o : clip.raw) {
    const v1::RawChunk& r = o.raw;
    if (r.device() != device || r.direction() == v1::RAW_DIRECTION_TO_DEVICE) continue;
    tp::CandumpEntry e;
    e.time_ns = r.host_ns();
    e.interface = "can0";
    e.frame.id = r.can_id();
    e.frame.extended = r.can_id() > 0x7FF;
    e.frame.dlc = static_cast<std::uint8_t>(std::min<std::size_t>(r.data().size(), 8));
    std::copy_n(r.data().begin(), e.frame.dlc, e.frame.data.begin());
    e.frame.host_ns = r.host_ns();
    text += tp::format_candump_line(e) + "\n";
    ++chunks;
  }
  return text;
}

}  // namespace

core::Nanos earliest_raw_ns(const ClipContents& clip) {
  core::Nanos t = 0;
  bool any = false;
  for (const OffsetRaw& o : clip.raw) {
    if (!any || o.raw.host_ns() < t) t = o.raw.host_ns();
    any = true;
  }
  return t;
}

std::optional<DeviceCapture> device_capture(const ClipContents& clip, v1::ClipDevice device, core::Nanos origin_ns) {
  const bool has = std::any_of(clip.raw.begin(), clip.raw.end(), [&](const OffsetRaw& o) { return o.raw.device() == device; });
  if (!has) return std::nullopt;
  const bool can = std::any_of(clip.raw.begin(), clip.raw.end(),
                               [&](const OffsetRaw& o) { return o.raw.device() == device && o.raw.can_id() != 0; });
  DeviceCapture out;
  if (can) {
    out.extension = "candump";
    out.text = candump_text(clip, device, out.chunks);
    return out;
  }
  out.extension = "cap";
  out.text = tp::format_capture_header(capture_header(clip, device, origin_ns));
  core::Nanos last = 0;
  for (const OffsetRaw& o : clip.raw) {
    const v1::RawChunk& r = o.raw;
    if (r.device() != device || r.data().empty()) continue;
    tp::CaptureChunk c;
    c.t_ns = std::max(last, r.host_ns() - origin_ns);  // the format wants non-decreasing times
    last = c.t_ns;
    c.dir = r.direction() == v1::RAW_DIRECTION_TO_DEVICE ? tp::Direction::to_device : tp::Direction::from_device;
    c.bytes.assign(r.data().begin(), r.data().end());
    out.text += tp::format_capture_chunk(c);
    ++out.chunks;
  }
  return out;
}

}  // namespace graspd::recorder
