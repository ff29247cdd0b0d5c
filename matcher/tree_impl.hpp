// Internal to the matcher: the move tree's in-memory view and the tree file layout shared by the builder,
// the file reader and the query.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "matcher/kd_index.hpp"
#include "matcher/move_tree.hpp"

namespace graspd::matcher::detail {

inline constexpr char kMagic[8] = {'G', 'R', 'S', 'P', 'T', 'R', 'E', 'E'};
inline constexpr std::uint32_t kFormatVersion = 2;     // written; version 1 (no context, no method) still loads
inline constexpr std::uint32_t kFormatVersionV1 = 1;

struct FileHeader {
  char magic[8];
  std::uint32_t format_version;
  std::uint32_t header_bytes;      // sizeof(FileHeader)
  std::uint64_t tree_version;      // hash of the parameters and every section's checksum
  std::uint64_t file_bytes;
  std::uint64_t tag_count;
  std::uint32_t clip_count;
  std::uint32_t hand_angles;
  std::uint32_t section_count;
  std::uint32_t has_keypoints;
  std::uint32_t interval;
  std::uint32_t leaf_max_size;
  std::uint32_t block_size;
  std::uint32_t reserved;
  double weights[3];               // velocity, pole, forearm
  double bands[6];                 // far lo hi, near lo hi, inside lo hi
  double zone_scales[2];           // inside, near
  double default_threshold;
  std::uint64_t header_checksum;   // of the bytes above and the section table
};
static_assert(sizeof(FileHeader) == 176);

enum class SectionId : std::uint32_t {
  clip_names = 1, features, cf, clip_rank, frame, arm, hand, has_keypoints, keypoints, index,
  context,  // version 2: 3 doubles a tag (TagContext: distance, approach, object size), or empty
  method,   // version 2: MethodRecord, the method and parameters the tree was built for
  clip_order  // version 2: the tag indices in (clip, frame) order, so a clip can be followed forward
};
inline constexpr std::uint32_t kSectionCount = 13;
inline constexpr std::uint32_t kSectionCountV1 = 10;
inline constexpr int kContextValues = 3;

// The method section: which method graspd serves from this tree unless told otherwise, and its parameters.
struct MethodRecord {
  std::uint32_t method;          // MatchMethod
  std::uint32_t arm_candidates;
  std::uint32_t neighbours;
  std::uint32_t reserved;
  double distance_scale_m;
  double approach_scale_mps;
  double size_scale_m;
  double distance_cap_m;
  double softening;
  double follow_margin;
  double search_eps;
};
static_assert(sizeof(MethodRecord) == 72);

struct SectionEntry {
  std::uint32_t id;
  std::uint32_t reserved;
  std::uint64_t offset;
  std::uint64_t bytes;
  std::uint64_t checksum;
};
static_assert(sizeof(SectionEntry) == 32);

// Roles of the KD indexes in the index section.
enum class PartKind : std::uint32_t { all = 0, band = 1, fallback = 2, block = 3 };
inline constexpr std::uint32_t kBlockRole = 4;  // role of the cf-ordered blocks

struct IndexPart {
  std::uint32_t role = 0;  // 0 = all tags, 1 + zone = that zone's band
  PartKind kind = PartKind::all;
  KdIndex index;
};

struct BandView {
  std::uint32_t begin = 0, end = 0;  // the band's tags [begin, end) in stored order (empty: begin == end)
  bool in_band = false;           // parts hold the band's tags; else its nearest-cf tags (the band is empty)
  double gap = 0.0;               // band gap of the fallback parts
  std::vector<const KdIndex*> parts;
};

// Everything the builder produced, in stored order (sorted by cf, clip, frame).
struct TreeContent {
  TreeParams params;
  std::vector<std::string> clip_names;  // sorted
  std::vector<double> features, cf, arm, hand, keypoints;
  std::vector<std::uint32_t> clip_rank;
  std::vector<std::int64_t> frame;
  std::vector<std::uint8_t> has_keypoints;
  std::vector<double> context;          // kContextValues a tag, or empty when some tag has no context
  std::vector<std::uint32_t> clip_order;  // tag indices by (clip rank, frame)
  std::uint32_t hand_angles = 0;
  std::vector<IndexPart> parts;
};

std::vector<std::byte> serialize_tree(const TreeContent& c);

// The open tree file of a loaded tree: the per-tag payloads are read from it with pread(2).
struct TreeFile {
  int fd = -1;
  TreeFile() = default;
  TreeFile(const TreeFile&) = delete;
  TreeFile& operator=(const TreeFile&) = delete;
  ~TreeFile();
};

}  // namespace graspd::matcher::detail

namespace graspd::matcher {

struct MoveTree::Impl {
  std::string name;                       // file path or "<memory>", for errors
  std::shared_ptr<const void> owner;      // keeps `bytes` alive (a vector or a mapping)
  std::span<const std::byte> bytes;
  TreeParams params;
  std::uint64_t version = 0;
  std::size_t n = 0;
  std::uint32_t clips = 0;
  std::uint32_t hand_angles = 0;
  bool keypoints = false;
  std::span<const std::uint32_t> clip_offsets;  // clips + 1
  std::span<const char> clip_chars;
  std::span<const double> features, cf, arm, hand, kp;
  std::span<const double> context;              // kContextValues a tag, or empty (a version 1 tree, or tags without)
  std::uint32_t format_version = 0;
  std::span<const std::uint32_t> clip_order;    // tag indices by (clip rank, frame); empty in a version 1 tree
  std::vector<std::uint32_t> clip_position;     // inverse of clip_order (built at load when clip_order exists)
  std::span<const std::uint32_t> clip_rank;
  std::span<const std::int64_t> frame;
  std::span<const std::uint8_t> has_kp;
  std::vector<std::uint8_t> has_kp_copy;  // a loaded tree's flags, out of the mapping (has_kp views it)
  std::vector<detail::IndexPart> parts;
  const detail::KdIndex* all = nullptr;
  std::vector<const detail::KdIndex*> blocks;  // consecutive ranges covering all tags, in stored order
  std::array<detail::BandView, kZoneCount> bands;
  std::shared_ptr<const detail::TreeFile> file;  // set for a tree loaded from a file

  // `count` values of a per-tag section (arm, hand, kp) from value `first`: pread(2) from the file when the tree
  // has one (its pages stay out of the process), else a copy from `bytes`. `what` and `tag` name them in errors.
  core::Status read_rows(std::span<const double> section, std::size_t first, std::size_t count, double* out,
                         const char* what, std::uint32_t tag) const;
};

// Parses impl.bytes (header, sections, indexes) into the views; errors name impl.name and the offset.
core::Status parse_tree(MoveTree::Impl& impl, Verify verify);

}  // namespace graspd::matcher
