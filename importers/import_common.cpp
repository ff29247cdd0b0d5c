// Segmentation, cf and sequence building shared by the importers.
#include "importers/import_common.hpp"

#include <cmath>
#include <cstdio>

namespace graspd::importers {

std::size_t ImportReport::frames_written() const {
  std::size_t n = 0;
  for (const SequenceSummary& s : sequences) n += s.frames;
  return n;
}

std::size_t ImportReport::frames_dropped() const {
  std::size_t n = 0;
  for (const SequenceSummary& s : sequences) n += s.dropped;
  return n;
}

namespace {

std::string two_digits(std::size_t i) {
  const std::string s = std::to_string(i);
  return s.size() < 2 ? "0" + s : s;
}

// The usable frames of one segment as a sequence whose object is the mean of their boxes; its summary goes into
// report.sequences when it has any.
matcher::FrameSequence build_sequence(const std::vector<TakeFrame>& frames, const Segment& s, const std::string& id,
                                      const ImportOptions& options, ImportReport& report) {
  matcher::FrameSequence fs;
  fs.id = id;
  fs.subject = options.subject;
  fs.object_name = options.object_name;
  fs.joint_names = options.joint_names;
  SequenceSummary sum{id, frames[s.onset].t_s, frames[s.grasp].t_s, frames[s.end].t_s, 0, 0, s.released, s.closest_m};
  core::Vec3 centre_sum, size_sum;
  std::size_t boxes = 0;
  for (std::size_t i = s.onset; i <= s.end; ++i) {
    if (frames[i].usable && frames[i].object) {
      centre_sum += frames[i].object->center_m;
      size_sum += frames[i].object->size_m;
      ++boxes;
    }
  }
  if (boxes == 0) return fs;
  fs.object.center_m = centre_sum * (1.0 / static_cast<double>(boxes));
  fs.object.size_m = size_sum * (1.0 / static_cast<double>(boxes));
  fs.object.margin_m = options.margin_m;
  for (std::size_t i = s.onset; i <= s.end; ++i) {
    const TakeFrame& f = frames[i];
    if (!f.usable || !f.object) {
      ++sum.dropped;
      continue;
    }
    matcher::FrameRecord r;
    r.sequence = id;
    r.subject = fs.subject;
    r.object_name = fs.object_name;
    r.object = fs.object;
    r.t_ns = std::llround(f.t_s * 1e9);
    r.positions = f.arm;
    r.effector_m = f.arm.wrist_m;
    r.hand_rad = f.hand_rad;
    r.keypoints_m = f.keypoints_m;
    r.cf = f.keypoints_m ? convergence_factor(fingertip_spread(*f.keypoints_m), report.spread) : 0.0;
    fs.frames.push_back(std::move(r));
  }
  sum.frames = fs.frames.size();
  report.sequences.push_back(sum);
  return fs;
}

}  // namespace

core::Result<ImportResult> assemble_sequences(const std::vector<TakeFrame>& frames, double frequency_hz,
                                              const ImportOptions& options, ImportReport report) {
  report.frames_in_take = frames.size();
  std::vector<double> spreads;
  for (const TakeFrame& f : frames) {
    if (!f.usable) continue;
    ++report.frames_usable;
    if (f.keypoints_m) spreads.push_back(fingertip_spread(*f.keypoints_m));
  }
  if (report.frames_usable == 0) return core::make_error(report.source + ": no frame has every mapped marker or joint");
  if (options.spread) {
    report.spread = *options.spread;
  } else {
    auto est = estimate_spread(spreads);
    if (!est) return core::make_error(report.source + ": cf: " + est.error().message);
    report.spread = *est;
    if (report.spread.flat_m - report.spread.fist_m < kNarrowSpreadFraction * report.spread.flat_m) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "cf: the fingertip spread varies by only %.1f mm over this take, so cf is dominated by "
                    "marker noise; give hand.flat_spread_m and hand.fist_spread_m from calibration poses",
                    (report.spread.flat_m - report.spread.fist_m) * 1e3);
      report.notes.push_back(buf);
    }
  }

  std::vector<std::optional<core::Vec3>> wrist(frames.size()), centre(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    wrist[i] = frames[i].wrist_m;
    if (frames[i].object) centre[i] = frames[i].object->center_m;
  }
  const Segmentation seg = segment_reaches(wrist, centre, frequency_hz, options.segment);
  report.left_out_at_start = seg.left_out_at_start;
  if (seg.segments.empty()) {
    return core::make_error(report.source +
                            ": no reach-to-grasp sequence found (the wrist's distance to the object spans " +
                            std::to_string(seg.rest_m - seg.near_m) + " m between its 5th and 95th percentiles)");
  }

  ImportResult out;
  for (std::size_t k = 0; k < seg.segments.size(); ++k) {
    const std::string id = options.take + "-r" + two_digits(k + 1);
    matcher::FrameSequence fs = build_sequence(frames, seg.segments[k], id, options, report);
    if (fs.frames.empty()) {
      report.notes.push_back(id + ": no usable frame, left out");
      continue;
    }
    out.sequences.push_back(std::move(fs));
  }
  out.report = std::move(report);
  return out;
}

std::string file_stem(const std::string& path) {
  std::size_t slash = path.rfind('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  std::size_t dot = base.rfind('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

std::string format_report(const ImportReport& r) {
  std::string s;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%s: %zu frames, %zu usable; %zu gaps interpolated (%zu frames), %zu left (%zu frames)\n",
                r.source.c_str(), r.frames_in_take, r.frames_usable, r.gaps.gaps_filled, r.gaps.frames_filled,
                r.gaps.gaps_left, r.gaps.frames_left);
  s += buf;
  for (const std::string& g : r.gap_lines) s += "  " + g + "\n";
  std::snprintf(buf, sizeof buf, "cf: flat spread %.4f m, fist spread %.4f m (%s)\n", r.spread.flat_m, r.spread.fist_m,
                r.spread.estimated ? "estimated from this take: 95th and 5th percentiles of the fingertip spread"
                                   : "from the map");
  s += buf;
  std::snprintf(buf, sizeof buf, "%zu sequences, %zu frames written, %zu frames dropped inside them\n",
                r.sequences.size(), r.frames_written(), r.frames_dropped());
  s += buf;
  if (r.left_out_at_start > 0) s += "left out: a reach already under way when the take starts\n";
  for (const SequenceSummary& q : r.sequences) {
    std::snprintf(buf, sizeof buf, "  %s  %7.2f–%7.2f s  grasp %7.2f s at %.3f m  %4zu frames  %3zu dropped%s\n",
                  q.id.c_str(), q.onset_s, q.end_s, q.grasp_s, q.closest_m, q.frames, q.dropped,
                  q.released ? "" : "  (no release: the take ends)");
    s += buf;
  }
  for (const std::string& n : r.notes) s += n + "\n";
  return s;
}

}  // namespace graspd::importers
