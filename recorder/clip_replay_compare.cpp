// Comparing re-fused frames with a clip's stored frames: pairing in order (clip_replay_align.hpp), max |Δ| per
// field, first mismatch.
#include <algorithm>
#include <array>
#include <cmath>

#include "recorder/clip_frame.hpp"
#include "recorder/clip_replay_align.hpp"
#include "recorder/clip_replay.hpp"

namespace graspd::recorder {
namespace {

enum Field { kT, kShoulder, kElbow, kWrist, kFingertips, kPalm, kHand, kCf, kFieldCount };
constexpr std::array<const char*, kFieldCount> kFieldNames = {"t_ns", "shoulder", "elbow", "wrist",
                                                              "fingertips", "palm", "hand_rad", "cf"};

template <class Values>
double max_abs_diff(const google::protobuf::RepeatedField<double>& stored, const Values& replayed) {
  double m = 0.0;
  const std::size_t n = std::min(static_cast<std::size_t>(stored.size()), replayed.size());
  for (std::size_t i = 0; i < n; ++i) m = std::max(m, std::abs(stored[static_cast<int>(i)] - replayed[i]));
  return m;
}

std::array<double, 3> flat(const core::Vec3& v) { return {v.x, v.y, v.z}; }
template <std::size_t N>
std::array<double, 3 * N> flat(const std::array<core::Vec3, N>& pts) {
  std::array<double, 3 * N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    out[3 * i] = pts[i].x, out[3 * i + 1] = pts[i].y, out[3 * i + 2] = pts[i].z;
  }
  return out;
}

template <std::size_t N>
double max_abs_diff(const std::array<double, N>& a, const std::array<double, N>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < N; ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// Positions through the one ClipFrame → FusedFrame conversion (a point the clip lacks is 0, so a mismatch);
// joint angles over the ones the clip stores (the glove's sensor count).
std::array<double, kFieldCount> deltas(const v1::ClipFrame& stored, const fusion::FusedFrame& r, bool positions) {
  const fusion::FusedFrame s = from_clip_frame(stored);
  std::array<double, kFieldCount> d{};
  d[kT] = static_cast<double>(std::llabs(s.t_ns - r.t_ns));
  if (positions) {
    d[kShoulder] = max_abs_diff(flat(s.shoulder), flat(r.shoulder));
    d[kElbow] = max_abs_diff(flat(s.elbow), flat(r.elbow));
    d[kWrist] = max_abs_diff(flat(s.wrist), flat(r.wrist));
    d[kFingertips] = max_abs_diff(flat(s.fingertips), flat(r.fingertips));
    d[kPalm] = max_abs_diff(flat(s.palm), flat(r.palm));
  }
  d[kHand] = max_abs_diff(stored.hand_rad(), r.hand_rad);
  d[kCf] = std::abs(s.cf - r.cf);
  return d;
}

std::array<double, kFieldCount> limits(const ReplayTolerance& t) {
  const double p = t.position_m;
  return {static_cast<double>(t.t_ns), p, p, p, p, p, t.hand_rad, t.cf};
}

struct Comparer {
  const std::vector<v1::ClipFrame>& stored;
  const std::vector<fusion::FusedFrame>& replayed;
  const ReplayTolerance& tol;
  FrameComparison out;
  std::array<FieldDelta, kFieldCount> fields{};
  std::size_t mixed = 0;  // paired frames out of tolerance in a field other than t_ns

  void mismatch(std::size_t frame, const std::string& field, double delta) {
    if (!out.first_mismatch) out.first_mismatch = FrameMismatch{frame, stored[frame].t_ns(), field, delta};
  }
  bool inside(std::size_t index, std::size_t size) const {
    return index >= tol.edge_frames && index + tol.edge_frames < size;
  }
  void pair(std::size_t i, std::size_t j) {
    ++out.paired;
    const v1::ClipFrame& s = stored[i];
    const fusion::FusedFrame& r = replayed[j];
    bool other_out = s.stale() != r.stale;
    if (other_out) {
      ++out.stale_mismatches;
      mismatch(i, "stale", 1.0);
    }
    const std::array<double, kFieldCount> d = deltas(s, r, !s.stale() && !r.stale);
    const std::array<double, kFieldCount> lim = limits(tol);
    for (std::size_t f = 0; f < kFieldCount; ++f) {
      if (d[f] > fields[f].max_abs) fields[f] = {kFieldNames[f], d[f], i};
      if (d[f] > lim[f]) mismatch(i, kFieldNames[f], d[f]);
      if (f != kT && d[f] > lim[f]) other_out = true;
    }
    if (other_out) ++mixed;
    else if (d[kT] > lim[kT]) note_t_only(i, d[kT]);
  }
  void note_t_only(std::size_t i, double dt) {
    if (out.t_ns_only++ == 0) out.t_ns_only_first = i;
    out.t_ns_only_last = i;
    out.t_ns_only_max = std::max(out.t_ns_only_max, dt);
  }
  void stored_only(std::size_t i) {
    ++out.stored_only;
    if (inside(i, stored.size())) ++out.unpaired_inside, mismatch(i, "unpaired", 1.0);
  }
  // A re-fused frame without a stored one is reported at the stored frame that follows it (the last one at the end).
  void replayed_only(std::size_t j, std::size_t next_stored) {
    ++out.replayed_only;
    if (!inside(j, replayed.size())) return;
    ++out.unpaired_inside;
    mismatch(std::min(next_stored, stored.size() - 1), "unpaired", 1.0);
  }
  // Stored order throughout: the frames left out before each pair, then the pair.
  void run() {
    std::vector<core::Nanos> stored_ns, replayed_ns;
    for (const v1::ClipFrame& f : stored) stored_ns.push_back(f.t_ns());
    for (const fusion::FusedFrame& f : replayed) replayed_ns.push_back(f.t_ns);
    std::size_t i = 0, j = 0;
    for (const auto& [pi, pj] : align_frames(stored_ns, replayed_ns, tol.edge_frames).pairs) {
      for (; i < pi; ++i) stored_only(i);
      for (; j < pj; ++j) replayed_only(j, pi);
      pair(i++, j++);
    }
    for (; i < stored.size(); ++i) stored_only(i);
    for (; j < replayed.size(); ++j) replayed_only(j, stored.size());
  }
};

}  // namespace

FrameComparison compare_frames(const std::vector<v1::ClipFrame>& stored, const std::vector<fusion::FusedFrame>& replayed,
                               const ReplayTolerance& tolerance) {
  Comparer c{stored, replayed, tolerance, {}, {}, 0};
  for (std::size_t f = 0; f < kFieldCount; ++f) c.fields[f].field = kFieldNames[f];
  c.out.stored = stored.size();
  c.out.replayed = replayed.size();
  if (!stored.empty()) c.run();
  c.out.fields.assign(c.fields.begin(), c.fields.end());
  c.out.match = !stored.empty() && !c.out.first_mismatch;
  c.out.only_t_ns = !c.out.match && c.out.t_ns_only > 0 && c.mixed == 0 && c.out.unpaired_inside == 0;
  return c.out;
}

}  // namespace graspd::recorder
