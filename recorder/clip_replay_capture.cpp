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

struct Span {
  core::Nanos first = 0, last = 0;
  std::size_t chunks = 0;
};

// The host times of the device's start-up copies (chunks = 0 when it has none).
Span startup_span(const ClipContents& clip, v1::ClipDevice device) {
  Span s;
  for (const OffsetRaw& o : clip.raw) {
    if (!o.raw.startup() || o.raw.device() != device) continue;
    if (s.chunks++ == 0) s.first = s.last = o.raw.host_ns();
    s.first = std::min(s.first, o.raw.host_ns());
    s.last = std::max(s.last, o.raw.host_ns());
  }
  return s;
}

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
    if (r.device() != device || r.startup() || r.direction() == v1::RAW_DIRECTION_TO_DEVICE) continue;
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
  core::Nanos t = 0, any_t = 0;
  bool take = false, any = false;
  for (const OffsetRaw& o : clip.raw) {
    if (!any || o.raw.host_ns() < any_t) any_t = o.raw.host_ns();
    any = true;
    if (o.raw.startup()) continue;
    if (!take || o.raw.host_ns() < t) t = o.raw.host_ns();
    take = true;
  }
  return take ? t : any_t;
}

core::Nanos startup_lead_ns(const ClipContents& clip) {
  core::Nanos longest = -1;
  for (const v1::ClipDevice d : {v1::CLIP_DEVICE_CYBERGLOVE, v1::CLIP_DEVICE_GYPSY}) {
    if (const Span s = startup_span(clip, d); s.chunks > 0) longest = std::max(longest, s.last - s.first);
  }
  return longest < 0 ? 0 : longest + kStartupGapNs;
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
  const core::Nanos lead = startup_lead_ns(clip);
  const Span startup = startup_span(clip, device);
  tp::CaptureHeader header = capture_header(clip, device, origin_ns - lead);
  if (startup.chunks > 0) {
    header.set("startup", std::to_string(startup.chunks) + " chunks recorded at host_ns " +
                              std::to_string(startup.first) + ".." + std::to_string(startup.last) +
                              ", moved to open the capture");
  }
  out.extension = "cap";
  out.text = tp::format_capture_header(header);
  // The start-up copies come first in the clip; they end kStartupGapNs before the lead is over.
  const auto capture_time = [&](const v1::RawChunk& r) {
    return r.startup() ? lead - kStartupGapNs - (startup.last - r.host_ns()) : r.host_ns() - origin_ns + lead;
  };
  core::Nanos last = 0;
  for (const OffsetRaw& o : clip.raw) {
    const v1::RawChunk& r = o.raw;
    if (r.device() != device || r.data().empty()) continue;
    tp::CaptureChunk c;
    c.t_ns = std::max(last, capture_time(r));  // the format wants non-decreasing times
    last = c.t_ns;
    c.dir = r.direction() == v1::RAW_DIRECTION_TO_DEVICE ? tp::Direction::to_device : tp::Direction::from_device;
    c.bytes.assign(r.data().begin(), r.data().end());
    out.text += tp::format_capture_chunk(c);
    ++out.chunks;
  }
  return out;
}

}  // namespace graspd::recorder
