// Replay, device side: raw chunks through the CyberGlove and Gypsy codecs (see clip_replay_devices.hpp).
#include "recorder/clip_replay_devices.hpp"

#include <algorithm>
#include <optional>
#include <span>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/sample.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/sample.hpp"
#include "recorder/clip_replay_startup.hpp"

namespace graspd::recorder {
namespace {

namespace cg = drivers::cyberglove;
namespace gy = drivers::gypsy;

constexpr std::size_t kMaxBadOffsets = 16;

const v1::ClipDeviceInfo* device_info(const ClipContents& clip, v1::ClipDevice device) {
  if (!clip.header) return nullptr;
  for (const v1::ClipDeviceInfo& d : clip.header->devices()) {
    if (d.device() == device) return &d;
  }
  return nullptr;
}

std::optional<long> option_int(const v1::ClipDeviceInfo* info, const std::string& key) {
  if (!info) return std::nullopt;
  const auto it = info->options().find(key);
  if (it == info->options().end()) return std::nullopt;
  try {
    std::size_t used = 0;
    const long v = std::stol(it->second, &used, 0);
    if (used == it->second.size()) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

std::span<const std::uint8_t> bytes_of(const v1::RawChunk& r) {
  return {reinterpret_cast<const std::uint8_t*>(r.data().data()), r.data().size()};
}

// Where the take's own start-up exchange is: from its first host→device chunk up to its last one. The
// device→host chunks inside are replies; those before it are records too (a trial whose device was lost and
// reconnected, or a glove left streaming). No host→device chunk: no exchange.
struct ExchangeSpan {
  std::size_t from = 0, to = 0;  // raw chunk indices [from, to)
  bool holds(std::size_t i) const { return i >= from && i < to; }
};

// Counts per direction, the device's time span, and where the take's start-up exchange is (the start-up copies at
// the head of the clip are counted apart).
ExchangeSpan count_chunks(const ClipContents& clip, v1::ClipDevice device, DeviceReplay& d) {
  ExchangeSpan exchange;
  for (std::size_t i = 0; i < clip.raw.size(); ++i) {
    const v1::RawChunk& r = clip.raw[i].raw;
    if (r.device() != device) continue;
    if (r.startup()) {  // the copied start-up exchange: counted, never decoded into samples
      ++d.startup_chunks;
      d.startup_bytes += r.data().size();
      continue;
    }
    if (r.direction() == v1::RAW_DIRECTION_TO_DEVICE) {
      if (d.chunks_to == 0) exchange.from = i;
      ++d.chunks_to;
      d.bytes_to += r.data().size();
      exchange.to = i + 1;
      continue;
    }
    if (d.chunks_from == 0) d.first_host_ns = r.host_ns();
    d.last_host_ns = r.host_ns();
    ++d.chunks_from;
    d.bytes_from += r.data().size();
  }
  return exchange;
}

// Names the device in `d`, notes whether the header lists it and counts its chunks; returns its header entry
// (nullptr when the header does not list it) and, in exchange, where the take's start-up exchange is.
const v1::ClipDeviceInfo* start_device(const ClipContents& clip, v1::ClipDevice device, const char* name,
                                       DeviceReplay& d, ExchangeSpan& exchange) {
  const v1::ClipDeviceInfo* info = device_info(clip, device);
  d.device = device;
  d.name = name;
  d.in_header = info != nullptr;
  exchange = count_chunks(clip, device, d);
  return info;
}

void count_events(const ClipContents& clip, v1::ClipDevice device, DeviceReplay& d) {
  for (const v1::TrialEvent& e : clip.events) {
    const bool gap = e.kind() == v1::TRIAL_EVENT_GAP || e.kind() == v1::TRIAL_EVENT_DEVICE_LOST;
    if (gap && e.device() == device) ++d.gap_events;
  }
}

void note_bad(DeviceReplay& d, std::uint64_t offset, std::uint64_t before, std::uint64_t after) {
  if (after > before && d.bad_chunk_offsets.size() < kMaxBadOffsets) d.bad_chunk_offsets.push_back(offset);
}

// The header's device options first; what the start-up exchange the clip carries says where they are silent
// (recorded clips name the port, not the negotiated format); then the calibration's sensor count.
// used_startup: the exchange decided something.
cg::RecordFormat glove_format(const v1::ClipDeviceInfo* info, const v1::ClipHeader* header,
                              const GloveStartupFormat& startup, bool& used_startup) {
  cg::RecordFormat f;
  used_startup = false;
  if (header && header->calibration().glove_sensors() > 0) f.sensors = header->calibration().glove_sensors();
  if (auto n = option_int(info, "sensors")) {
    f.sensors = static_cast<int>(*n);
  } else if (startup.sensors) {
    f.sensors = *startup.sensors;
    used_startup = true;
  }
  const auto flag = [&](const char* key, std::optional<bool> from_startup) {
    if (auto v = option_int(info, key)) return *v != 0;
    used_startup = used_startup || from_startup.has_value();
    return from_startup.value_or(false);
  };
  f.timestamp = flag("timestamp", startup.timestamp);
  f.status = flag("status", startup.status);
  f.hires = flag("hires", startup.hires ? std::optional<bool>(true) : std::nullopt);
  if (f.hires) f.sensors = static_cast<int>(cg::kHiresSensors);
  f.sensors = std::clamp(f.sensors, 1, static_cast<int>(cg::kMaxSensors));
  return f;
}

// Tick steps longer than 1.5 × the median step: records the glove timed but the clip does not hold.
std::uint64_t glove_gaps(const std::vector<core::GloveSample>& samples) {
  std::vector<core::Nanos> steps;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (samples[i].device_ns && samples[i - 1].device_ns) {
      steps.push_back(*samples[i].device_ns - *samples[i - 1].device_ns);
    }
  }
  if (steps.size() < 2) return 0;
  std::vector<core::Nanos> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const core::Nanos limit = sorted[sorted.size() / 2] * 3 / 2;
  return static_cast<std::uint64_t>(std::count_if(steps.begin(), steps.end(), [&](core::Nanos s) { return s > limit; }));
}

void decode_glove(const ClipContents& clip, DecodedDevices& out) {
  DeviceReplay& d = out.glove;
  const v1::ClipDevice dev = v1::CLIP_DEVICE_CYBERGLOVE;
  ExchangeSpan exchange;
  const v1::ClipDeviceInfo* info = start_device(clip, dev, "cyberglove", d, exchange);
  bool used_startup = false;
  const cg::RecordFormat format =
      glove_format(info, clip.header ? &*clip.header : nullptr, glove_format_from_startup(clip), used_startup);
  d.format = "sensors " + std::to_string(format.sensors) + (format.timestamp ? ", timestamp" : "") +
             (format.status ? ", status" : "") + (format.hires ? ", hires" : "") +
             (used_startup ? "; from the start-up exchange" : "");
  cg::Decoder dec(format);
  dec.expect_records();
  cg::RecordClock clock(format.hires);
  for (std::size_t i = 0; i < clip.raw.size(); ++i) {
    const v1::RawChunk& r = clip.raw[i].raw;
    if (r.device() != dev || r.startup() || r.direction() == v1::RAW_DIRECTION_TO_DEVICE) continue;
    if (exchange.holds(i)) {
      d.handshake_bytes += r.data().size();
      continue;
    }
    const std::uint64_t lost_before = dec.counters().discarded_bytes + dec.counters().bad_records;
    std::span<const std::uint8_t> in = bytes_of(r);
    while (!in.empty()) {
      cg::Event ev;
      in = in.subspan(dec.next(in, ev));
      if (ev.kind == cg::EventKind::record) out.glove_samples.push_back(clock.sample(ev.record, r.host_ns()));
    }
    note_bad(d, clip.raw[i].offset, lost_before, dec.counters().discarded_bytes + dec.counters().bad_records);
  }
  dec.finish();
  d.records = dec.counters().records;
  d.bad_records = dec.counters().bad_records;
  d.discarded_bytes = dec.counters().discarded_bytes;
  d.resyncs = dec.counters().resyncs;
  d.gaps = glove_gaps(out.glove_samples);
  count_events(clip, dev, d);
}

bool exo_is_can(const ClipContents& clip, const v1::ClipDeviceInfo* info) {
  if (info && info->transport() == "can") return true;
  return std::any_of(clip.raw.begin(), clip.raw.end(), [](const OffsetRaw& r) {
    return r.raw.device() == v1::CLIP_DEVICE_GYPSY && r.raw.can_id() != 0;
  });
}

template <class Stats>
void exo_counts(DeviceReplay& d, const Stats& stats, const gy::CounterTracker& tracker) {
  d.records = stats.frames;
  d.bad_records = stats.bad_frames;
  d.discarded_bytes = stats.discarded_bytes;
  d.gaps = tracker.gaps;
  d.lost_frames = tracker.lost_frames;
}

void decode_exo(const ClipContents& clip, DecodedDevices& out) {
  DeviceReplay& d = out.exo;
  const v1::ClipDevice dev = v1::CLIP_DEVICE_GYPSY;
  ExchangeSpan exchange;  // the exoskeleton is not commanded: every device→host chunk is decoded
  const v1::ClipDeviceInfo* info = start_device(clip, dev, "gypsy", d, exchange);
  const long rate = std::max(1L, option_int(info, "rate_hz").value_or(120));
  const bool can = exo_is_can(clip, info);
  gy::CanConfig cfg;
  cfg.base_id = static_cast<std::uint32_t>(option_int(info, "can_base_id").value_or(gy::kDefaultCanBaseId));
  cfg.channels = static_cast<int>(std::clamp(option_int(info, "channels").value_or(18), 1L, long{gy::kMaxChannels}));
  d.format = can ? "can, " + std::to_string(cfg.channels) + " channels" : std::string("serial");
  d.format += ", " + std::to_string(rate) + " Hz";
  gy::SerialDecoder serial;
  gy::CanReassembler reassembler(cfg);
  gy::FrameClock frames(static_cast<int>(rate));
  for (const OffsetRaw& o : clip.raw) {
    const v1::RawChunk& r = o.raw;
    if (r.device() != dev || r.startup() || r.direction() == v1::RAW_DIRECTION_TO_DEVICE) continue;
    if (can) {
      const std::uint64_t before = reassembler.stats().bad_frames + reassembler.stats().malformed;
      gy::CanRecord rec{r.can_id(), r.can_id() > 0x7FF, static_cast<std::uint8_t>(std::min<std::size_t>(r.data().size(), 8)), {}};
      std::copy_n(r.data().begin(), rec.dlc, rec.data.begin());
      gy::Frame f;
      if (reassembler.feed(rec, f).frame) out.exo_samples.push_back(frames.sample(f, r.host_ns()));
      note_bad(d, o.offset, before, reassembler.stats().bad_frames + reassembler.stats().malformed);
      continue;
    }
    const std::uint64_t before = serial.stats().discarded_bytes;
    serial.feed(bytes_of(r), [&](const gy::Frame& f, std::uint32_t) {
      out.exo_samples.push_back(frames.sample(f, r.host_ns()));
    });
    note_bad(d, o.offset, before, serial.stats().discarded_bytes);
  }
  if (can) {
    reassembler.finish();
    exo_counts(d, reassembler.stats(), reassembler.counters());
  } else {
    serial.finish();
    exo_counts(d, serial.stats(), serial.counters());
    d.resyncs = serial.stats().resyncs;
  }
  count_events(clip, dev, d);
}

}  // namespace

DecodedDevices decode_devices(const ClipContents& clip) {
  DecodedDevices out;
  decode_glove(clip, out);
  decode_exo(clip, out);
  return out;
}

}  // namespace graspd::recorder
