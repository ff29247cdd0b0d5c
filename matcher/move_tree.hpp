// The two-layer move tree (paper §3.3–3.5): layer 1 KD-trees over the 9-D arm feature, layer 2 the
// convergence-factor bands. The tags are stored sorted by (cf, clip, frame) so each band is one range of them.
// A tree is immutable once built; it is a view of one buffer (built in memory or a mapped tree file).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"
#include "matcher/tag.hpp"
#include "matcher/zones.hpp"

namespace graspd::matcher {

// What graspd serves from a tree (matcher/PARAMETERS.md measures both):
// - paper: the query of docs/tags-and-queries.md exactly (the zone's cf band over the arm-nearest tags, one tag's
//   hand).
// - blend: C1 = the `arm_candidates` (32) tags nearest on the arm feature; each is scored by its arm distance and by
//   how far its context (TagContext: distance to the object, approach speed, object size) is from the query's, each
//   difference divided by its scale; C2 = the `neighbours` best; the served hand is their mean weighted by
//   1 / (score + softening). The cf the bands ask for is thus learned from the tags recorded at the same distance,
//   approach and object size, and several tags are blended instead of one. Needs tags with context.
enum class MatchMethod : std::uint32_t { paper = 0, blend = 1 };
std::string_view match_method_name(MatchMethod m);  // paper | blend
std::optional<MatchMethod> match_method_from_name(std::string_view name);

struct BlendParams {
  std::uint32_t arm_candidates = 32;  // C1
  std::uint32_t neighbours = 8;       // C2, blended
  double distance_scale_m = 0.05;     // a distance difference of this counts as 1 of arm distance
  double approach_scale_mps = 0.25;   // an approach speed difference of this counts as 1
  double size_scale_m = 0.02;         // an object size difference of this counts as 1
  double distance_cap_m = 0.6;        // distances beyond this compare as this (far is far)
  double softening = 0.05;            // weight = 1 / (score + softening)
  double follow_margin = 1.0;         // the followed clip is kept while it scores within this of the best
  double search_eps = 1.0;            // C1's KD search may return tags up to (1 + eps) x the true 32nd distance
  friend bool operator==(const BlendParams&, const BlendParams&) = default;
};
// Errors name the parameter: counts 1..4096 (neighbours <= arm_candidates), scales, cap and softening > 0, follow
// margin and search eps >= 0.
core::Status check_blend(const BlendParams& b);

struct TreeParams {
  std::uint32_t interval = 10;    // frames between tags (recorded for `tree info`)
  FeatureWeights weights;
  BandParams bands;
  ZoneParams zones;
  double default_threshold = 0.6; // arm threshold τ used when a query names none
  std::uint32_t leaf_max_size = 12;
  std::uint32_t block_size = 2048; // tags per cf-ordered block (the fallback search walks blocks outward)
  MatchMethod method = MatchMethod::paper;  // what graspd serves from the tree unless its configuration says
  BlendParams blend;
  friend bool operator==(const TreeParams&, const TreeParams&) = default;
};

struct MatchQuery {
  ArmComponents arm;
  core::Vec3 effector_m;  // the end effector (wrist), lab frame
  ObjectBox object;
};

// The answer and what the hysteresis of live use needs to know about C1 and C2.
struct MatchAnswer {
  bool found = false;        // false only for an empty tree
  std::uint32_t tag = 0;     // index of the chosen tag in the tree (or in the span given to brute_force_match)
  double distance = 0.0;     // arm distance of the chosen tag
  Zone zone = Zone::far;
  bool fallback = false;     // C1 or C2 fell back
  bool c1_all = false;       // no tag within τ: C1 = all tags
  double c2_gap = 0.0;       // band gap shared by C2's tags (0: C2 is in the band)
};

// The progress of a long step: done out of total.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

enum class Verify { structure, full };  // full also checks the checksums of the bulk sections

struct TreeStats {
  std::size_t tags = 0;
  std::size_t clips = 0;
  std::size_t hand_angles = 0;
  bool keypoints = false;
  struct Part {
    std::string role;        // "all" or the zone name
    std::string kind;        // "band" | "fallback" (the band is empty: its nearest cf) | "all"
    std::size_t begin = 0, end = 0, nodes = 0;
    double cf_min = 0, cf_max = 0;
  };
  std::vector<Part> parts;
  ArmFeature feature_min{}, feature_max{};
  double cf_min = 0, cf_max = 0;
  std::size_t file_bytes = 0;
  std::size_t index_bytes = 0;
  std::size_t blocks = 0;  // cf-ordered blocks with their own KD index
};

class MoveTree {
 public:
  MoveTree();
  ~MoveTree();
  MoveTree(MoveTree&&) noexcept;
  MoveTree& operator=(MoveTree&&) noexcept;

  // Errors name the tag (clip and frame) that is wrong: duplicate (clip, frame), non-finite values, hand sizes
  // that differ between tags.
  static core::Result<MoveTree> build(std::vector<Tag> tags, const TreeParams& params = {}, const ProgressFn& progress = {});
  // The tree file (tree_file.cpp); errors name the file and the byte offset. Verify::full also hashes the bulk
  // sections, reading them with pread so that their pages are not mapped (graspd loads with it).
  static core::Result<MoveTree> load(const std::string& path, Verify verify = Verify::structure);
  // The same from a descriptor open for reading (the tree owns and closes it, also on an error); `name` is the
  // file's name in messages. graspd opens a requested tree through its checked opener, then loads it with this.
  static core::Result<MoveTree> load_fd(int fd, const std::string& name, Verify verify = Verify::structure);
  static core::Result<MoveTree> from_bytes(std::vector<std::byte> bytes, const std::string& name = "<memory>",
                                           Verify verify = Verify::full);
  core::Status save(const std::string& path) const;
  std::span<const std::byte> bytes() const;

  std::size_t size() const;
  bool empty() const { return size() == 0; }
  const TreeParams& params() const;
  std::uint64_t version() const;      // content hash of the tags and parameters
  std::string version_hex() const;
  std::size_t clip_count() const;
  std::size_t hand_angles() const;

  std::string_view clip(std::uint32_t i) const;
  std::uint32_t clip_rank(std::uint32_t i) const;  // rank of the clip id in string order
  std::int64_t frame(std::uint32_t i) const;
  double cf(std::uint32_t i) const;
  const double* feature(std::uint32_t i) const;
  // A tree loaded from a file reads these per-tag payloads with pread(2) instead of through its mapping, so
  // graspd's resident memory holds the index data, not every handshape ever chosen; errors name the file, the
  // byte offset and the tag (an I/O error, or a file truncated under a running daemon).
  core::Result<ArmComponents> arm(std::uint32_t i) const;
  core::Result<Handshape> hand(std::uint32_t i) const;
  core::Result<Tag> tag(std::uint32_t i) const;
  TreeStats stats() const;
  std::uint32_t format_version() const;  // of the file it was loaded from (a built tree: the current one)

  // Context of every tag (TagContext), when every tag had one at build time; a version 1 tree has none.
  bool has_context() const;
  TagContext context(std::uint32_t i) const;
  // The k tags nearest f on the arm feature, nearest first (ties: the tie rule); fewer when the tree is smaller.
  // eps > 0 allows nanoflann's approximation (each found tag is at most (1 + eps) times farther than the true k-th).
  struct Neighbour {
    std::uint32_t index = 0;
    double distance = 0.0;
  };
  void nearest_k(const ArmFeature& f, std::size_t k, std::vector<Neighbour>& out, float eps = 0.0f) const;
  // The tag after i in its clip (frame order), if any; none in a version 1 tree.
  std::optional<std::uint32_t> next_in_clip(std::uint32_t i) const;

  ArmFeature feature_of(const ArmComponents& arm) const { return arm_feature(arm, params().weights); }
  Zone zone_of(const MatchQuery& q) const { return classify_zone(q.effector_m, q.object, params().zones); }

  // The query of docs/tags-and-queries.md. threshold < 0 means params().default_threshold.
  MatchAnswer match(const MatchQuery& q, double threshold = -1.0) const;
  MatchAnswer match(const ArmFeature& f, Zone zone, double threshold) const;
  // The same answer by scanning every tag (the reference the tests and benchmarks compare against).
  MatchAnswer match_brute_force(const ArmFeature& f, Zone zone, double threshold) const;

  // (distance, clip, frame) order of two tags at given distances: the tie rule.
  bool better(double da, std::uint32_t a, double db, std::uint32_t b) const;

  struct Impl;  // internal (matcher/tree_impl.hpp)
  struct NearBand {
    bool found = false;
    std::uint32_t index = 0;
    double distance = 0.0;
  };

 private:
  NearBand nearest_to_band(const ArmFeature& f, double tau, Zone zone, double* gap) const;
  std::unique_ptr<Impl> impl_;
};

// The literal definition over a list of tags (clip ids compared as strings); index into `tags`.
MatchAnswer brute_force_match(std::span<const Tag> tags, const MatchQuery& q, double threshold,
                              const TreeParams& params = {});

}  // namespace graspd::matcher
