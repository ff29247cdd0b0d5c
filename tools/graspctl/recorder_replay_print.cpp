// Text and JSON forms of a clip replay report (see recorder_replay_print.hpp).
#include "tools/graspctl/recorder_replay_print.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace graspd::tools::clip_replay {
namespace {

namespace rec = graspd::recorder;

std::string offsets(const rec::DeviceReplay& d) {
  std::string s;
  for (std::uint64_t o : d.bad_chunk_offsets) s += (s.empty() ? "" : ", ") + std::to_string(o);
  return s;
}

std::string device_text(const rec::DeviceReplay& d) {
  std::string s = fmt::format("{} ({}): {} chunks device->host ({} bytes), {} host->device ({} bytes)", d.name,
                              d.format, d.chunks_from, d.bytes_from, d.chunks_to, d.bytes_to);
  if (d.handshake_bytes) s += fmt::format(", {} bytes of start-up replies", d.handshake_bytes);
  if (d.startup_chunks) {
    s += fmt::format("\n  start-up exchange copied into the take: {} chunks ({} bytes), not decoded", d.startup_chunks,
                     d.startup_bytes);
  }
  s += fmt::format("\n  {} records, {} bad records, {} discarded bytes, {} resyncs, {} gaps", d.records,
                   d.bad_records, d.discarded_bytes, d.resyncs, d.gaps);
  if (d.lost_frames) s += fmt::format(" ({} frames lost by the counter)", d.lost_frames);
  if (d.gap_events) s += fmt::format(", {} gap/lost events in the clip", d.gap_events);
  if (!d.bad_chunk_offsets.empty()) s += "\n  bad bytes in the raw chunks at offsets " + offsets(d);
  return s + "\n";
}

std::string field_value(const rec::FieldDelta& f) {
  if (f.field == "t_ns") return fmt::format("{:.3f} ms", f.max_abs / 1e6);
  if (f.field == "hand_rad" || f.field == "cf") return fmt::format("{:.3g}", f.max_abs);
  return fmt::format("{:.3f} mm", f.max_abs * 1e3);
}

nlohmann::json device_json(const rec::DeviceReplay& d) {
  return {{"device", d.name}, {"format", d.format}, {"in_header", d.in_header}, {"chunks_from_device", d.chunks_from},
          {"chunks_to_device", d.chunks_to}, {"bytes_from_device", d.bytes_from}, {"bytes_to_device", d.bytes_to},
          {"handshake_bytes", d.handshake_bytes}, {"startup_chunks", d.startup_chunks},
          {"startup_bytes", d.startup_bytes}, {"records", d.records}, {"bad_records", d.bad_records},
          {"discarded_bytes", d.discarded_bytes}, {"resyncs", d.resyncs}, {"gaps", d.gaps},
          {"lost_frames", d.lost_frames}, {"gap_events", d.gap_events}, {"bad_chunk_offsets", d.bad_chunk_offsets}};
}

std::string clock_text(const char* device, const rec::ClockWarmup& w) {
  if (w.prior_observations == 0) return fmt::format("{} clock fit: started at the take's first sample; {}\n", device, w.why);
  return fmt::format("{} clock fit: {} prior observations on the line of the take's first {}; {}\n", device,
                     w.prior_observations, w.segment_observations, w.why);
}

nlohmann::json clock_json(const rec::ClockWarmup& w) {
  return {{"prior_observations", w.prior_observations}, {"segment_observations", w.segment_observations},
          {"why", w.why}};
}

// Which frames are out in time alone, and why a replay cannot always rebuild their time.
std::string t_ns_only_text(const rec::FrameComparison& c) {
  return fmt::format("{} frame{} (stored frames {}-{}) differ in frame time alone, by up to {:.3f} ms, while hand_rad, "
                     "cf, positions and stale flags agree. A frame's time is the recorder's device-clock fit at that "
                     "sample; the clip keeps the arrivals the fit was made of but not the fit's state at the take's "
                     "start, which the replay rebuilds from the take's own arrivals: the recorder's fit had learnt an "
                     "offset they do not show (e.g. arrivals that were later or earlier before the take than in it)",
                     c.t_ns_only, c.t_ns_only == 1 ? "" : "s", c.t_ns_only_first, c.t_ns_only_last,
                     c.t_ns_only_max / 1e6);
}

nlohmann::json tolerance_json(const rec::ReplayTolerance& t) {
  return {{"t_ns", t.t_ns}, {"position_m", t.position_m}, {"hand_rad", t.hand_rad}, {"cf", t.cf},
          {"edge_frames", t.edge_frames}};
}

}  // namespace

std::string report_text(const rec::ClipReplay& r, const rec::ReplayTolerance& tol, double seconds) {
  const rec::FrameComparison& c = r.comparison;
  std::string s = fmt::format("clip {}: {} stored frames\n", r.contents.header->clip_name(), c.stored);
  s += device_text(r.glove) + device_text(r.exo);
  for (const rec::SkippedChunk& k : r.contents.skipped) {
    s += fmt::format("damaged: bad chunk at offset {} ({}), read on from offset {}\n", k.bad.offset, k.bad.reason,
                     k.resumed_at);
  }
  for (const std::string& n : r.notes) s += "note: " + n + "\n";
  if (r.re_fused) {
    s += clock_text("cyberglove", r.clocks.glove) + clock_text("gypsy", r.clocks.exo);
    s += fmt::format("re-fused: {} frames ({} stale, {} extrapolated), waiting up to {:.0f} ms for the arm ({})\n",
                     r.frames.size(), r.fuser_stats.stale_frames, r.fuser_stats.extrapolated_frames,
                     static_cast<double>(r.max_delay_ns) / 1e6, r.max_delay_from);
    s += fmt::format("compare: {} paired, {} stored only, {} re-fused only ({} away from the clip's ends), {} stale "
                     "flags differ\n  max |d|:",
                     c.paired, c.stored_only, c.replayed_only, c.unpaired_inside, c.stale_mismatches);
    for (const rec::FieldDelta& f : c.fields) s += fmt::format(" {} {} (frame {});", f.field, field_value(f), f.at_frame);
    s.back() = '\n';
  }
  s += fmt::format("tolerance: t_ns {:.3f} ms, positions {:.3f} mm, hand_rad {:g} rad, cf {:g}, {} unpaired frames "
                   "allowed at each end\n",
                   static_cast<double>(tol.t_ns) / 1e6, tol.position_m * 1e3, tol.hand_rad, tol.cf, tol.edge_frames);
  if (c.match) {
    s += "result: match\n";
  } else if (c.only_t_ns) {
    s += fmt::format("result: MISMATCH in t_ns only: {}\n", t_ns_only_text(c));
  } else if (c.first_mismatch) {
    const rec::FrameMismatch& m = *c.first_mismatch;
    s += fmt::format("result: MISMATCH, first at stored frame {} (t_ns {}): {} |d| = {:g}\n", m.frame, m.t_ns, m.field,
                     m.delta);
    if (c.t_ns_only > 0) s += "  and in t_ns only: " + t_ns_only_text(c) + "\n";
  } else {
    s += "result: MISMATCH, nothing to compare\n";
  }
  s += fmt::format("replay: {:.3f} s, {:.0f} frames/s\n", seconds, seconds > 0 ? r.frames.size() / seconds : 0.0);
  return s;
}

std::string report_json(const rec::ClipReplay& r, const rec::ReplayTolerance& tol, double seconds) {
  const rec::FrameComparison& c = r.comparison;
  nlohmann::json j;
  j["clip"] = r.contents.header->clip_name();
  j["devices"] = {device_json(r.glove), device_json(r.exo)};
  nlohmann::json skipped = nlohmann::json::array();
  for (const rec::SkippedChunk& k : r.contents.skipped) {
    skipped.push_back({{"offset", k.bad.offset}, {"reason", k.bad.reason}, {"resumed_at", k.resumed_at}});
  }
  j["bad_chunks"] = skipped;
  j["notes"] = r.notes;
  j["re_fused"] = r.re_fused;
  j["max_delay_ns"] = r.max_delay_ns;
  j["max_delay_from"] = r.max_delay_from;
  j["refused"] = r.re_fused;  // deprecated: the old name of re_fused (same value), kept for existing scripts
  j["clocks"] = {{"cyberglove", clock_json(r.clocks.glove)}, {"gypsy", clock_json(r.clocks.exo)}};
  nlohmann::json fields = nlohmann::json::object();
  for (const rec::FieldDelta& f : c.fields) fields[f.field] = {{"max_abs", f.max_abs}, {"frame", f.at_frame}};
  j["compare"] = {{"stored", c.stored}, {"replayed", c.replayed}, {"paired", c.paired},
                  {"stored_only", c.stored_only}, {"replayed_only", c.replayed_only},
                  {"unpaired_inside", c.unpaired_inside}, {"stale_mismatches", c.stale_mismatches},
                  {"fields", fields}, {"match", c.match}};
  if (c.t_ns_only > 0) {
    j["compare"]["t_ns_only"] = {{"frames", c.t_ns_only}, {"first", c.t_ns_only_first}, {"last", c.t_ns_only_last},
                                 {"max_abs", c.t_ns_only_max}, {"only", c.only_t_ns}};
  }
  if (c.first_mismatch) {
    j["compare"]["first_mismatch"] = {{"frame", c.first_mismatch->frame}, {"t_ns", c.first_mismatch->t_ns},
                                      {"field", c.first_mismatch->field}, {"delta", c.first_mismatch->delta}};
  }
  j["tolerance"] = tolerance_json(tol);
  j["seconds"] = seconds;
  j["frames_per_second"] = seconds > 0 ? static_cast<double>(r.frames.size()) / seconds : 0.0;
  return j.dump();
}

}  // namespace graspd::tools::clip_replay
