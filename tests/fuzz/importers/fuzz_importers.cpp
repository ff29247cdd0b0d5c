// libFuzzer target for the importers' readers. Byte 0 picks the reader (mod 3): 0 = parse_qualisys_tsv, 1 =
// parse_bvh, 2 = read_frames, on the rest. Invariants (checked with __builtin_trap): no exception escapes; errors
// name the source; an accepted take has one position per marker and frame, survives gap filling (which never
// empties a seen frame) and segmentation (bounds inside the take, onset ≤ grasp ≤ end, in order); an accepted BVH
// poses its first and last frames; accepted frames format to text that reads back to the same text.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>

#include "importers/bvh.hpp"
#include "importers/gaps.hpp"
#include "importers/qualisys_tsv.hpp"
#include "importers/segment.hpp"
#include "matcher/frames_io.hpp"

namespace im = graspd::importers;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

void fuzz_tsv(std::string_view text) {
  std::istringstream in{std::string(text)};
  auto take = im::parse_qualisys_tsv(in, "fuzz.tsv");
  if (!take) {
    require(take.error().message.rfind("fuzz.tsv", 0) == 0);
    return;
  }
  require(take->tracks.size() == take->names.size());
  for (im::MarkerTrack& t : take->tracks) {
    require(t.size() == take->frames());
    std::size_t seen = 0, after = 0;
    for (const auto& p : t) seen += p.has_value();
    im::fill_short_gaps(t, 3);
    for (const auto& p : t) after += p.has_value();
    require(after >= seen);
  }
  if (take->tracks.size() < 2) return;
  const auto seg = im::segment_reaches(take->tracks[0], take->tracks[1], take->frequency_hz);
  std::size_t previous_end = 0;
  for (std::size_t k = 0; k < seg.segments.size(); ++k) {
    const im::Segment& s = seg.segments[k];
    require(s.onset <= s.grasp && s.grasp <= s.end && s.end < take->frames());
    require(k == 0 || s.onset > previous_end);
    previous_end = s.end;
  }
}

void fuzz_bvh(std::string_view text) {
  std::istringstream in{std::string(text)};
  auto s = im::parse_bvh(in, "fuzz.bvh");
  if (!s) {
    require(s.error().message.rfind("fuzz.bvh", 0) == 0);
    return;
  }
  require(!s->joints.empty() && s->frame_time_s > 0);
  if (s->motion.empty()) return;
  for (std::size_t f : {std::size_t{0}, s->motion.size() - 1}) {
    const im::BvhPose p = im::bvh_pose(*s, f);
    require(p.position.size() == s->joints.size());
    for (std::size_t j = 0; j < s->joints.size(); ++j) {
      const double a = im::twist_angle(p.local[j], {1, 0, 0});
      require(!(a > 3.1415927) && !(a < -3.1415927));
      (void)p.end_site(*s, j);
    }
  }
}

void fuzz_frames(std::string_view text) {
  std::istringstream in{std::string(text)};
  auto seqs = graspd::matcher::read_frames(in, "fuzz.jsonl");
  if (!seqs) {
    require(seqs.error().message.rfind("fuzz.jsonl", 0) == 0);
    return;
  }
  const std::string out = graspd::matcher::format_frames(*seqs);
  std::istringstream again(out);
  auto back = graspd::matcher::read_frames(again, "again.jsonl");
  require(back.ok() && graspd::matcher::format_frames(*back) == out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 3) {
    case 0: fuzz_tsv(rest); break;
    case 1: fuzz_bvh(rest); break;
    default: fuzz_frames(rest); break;
  }
  return 0;
}
