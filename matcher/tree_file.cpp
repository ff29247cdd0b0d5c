// The versioned tree file: layout, writing, mapping and checking (errors name the file and the byte offset).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <fstream>

#include "matcher/tree_impl.hpp"

namespace graspd::matcher {

using detail::ByteReader;
using detail::ByteWriter;
using detail::FileHeader;
using detail::SectionEntry;
using detail::SectionId;

namespace {

void put_params(FileHeader& h, const TreeParams& p) {
  h.interval = p.interval;
  h.leaf_max_size = p.leaf_max_size;
  h.block_size = p.block_size;
  h.weights[0] = p.weights.velocity;
  h.weights[1] = p.weights.pole;
  h.weights[2] = p.weights.forearm;
  const CfBand* b[3] = {&p.bands.far, &p.bands.near, &p.bands.inside};
  for (int i = 0; i < 3; ++i) {
    h.bands[2 * i] = b[i]->lo;
    h.bands[2 * i + 1] = b[i]->hi;
  }
  h.zone_scales[0] = p.zones.inside_scale;
  h.zone_scales[1] = p.zones.near_scale;
  h.default_threshold = p.default_threshold;
}

TreeParams get_params(const FileHeader& h) {
  TreeParams p;
  p.interval = h.interval;
  p.leaf_max_size = h.leaf_max_size;
  p.block_size = h.block_size;
  p.weights = {h.weights[0], h.weights[1], h.weights[2]};
  p.bands.far = {h.bands[0], h.bands[1]};
  p.bands.near = {h.bands[2], h.bands[3]};
  p.bands.inside = {h.bands[4], h.bands[5]};
  p.zones = {h.zone_scales[0], h.zone_scales[1]};
  p.default_threshold = h.default_threshold;
  return p;
}

// Hash of the header fields from tag_count up to (not including) the header checksum, then the section checksums.
std::uint64_t tree_version(const FileHeader& h, std::span<const SectionEntry> table) {
  detail::Hash64 hash;
  const auto* p = reinterpret_cast<const std::byte*>(&h);
  const std::size_t from = offsetof(FileHeader, tag_count);
  hash.update(p + from, offsetof(FileHeader, header_checksum) - from);
  for (const SectionEntry& s : table) hash.update(&s.checksum, sizeof s.checksum);
  return hash.value();
}

std::uint64_t header_checksum(const FileHeader& h, std::span<const SectionEntry> table) {
  detail::Hash64 hash;
  hash.update(&h, offsetof(FileHeader, header_checksum));
  hash.update(table.data(), table.size_bytes());
  return hash.value();
}

template <class T>
void section(ByteWriter& w, std::vector<SectionEntry>& table, SectionId id, std::span<const T> data) {
  w.align(64);
  SectionEntry e{static_cast<std::uint32_t>(id), 0, w.size(), data.size_bytes(), 0};
  w.put_span(data);
  table.push_back(e);
}

}  // namespace

namespace detail {

std::vector<std::byte> serialize_tree(const TreeContent& c) {
  std::vector<std::byte> out;
  ByteWriter w(out);
  FileHeader h{};
  w.put(h);
  std::vector<SectionEntry> table;
  w.put_span(std::span<const SectionEntry>(std::vector<SectionEntry>(kSectionCount)));

  std::vector<std::uint32_t> offsets{0};
  std::string chars;
  for (const std::string& s : c.clip_names) {
    chars += s;
    offsets.push_back(static_cast<std::uint32_t>(chars.size()));
  }
  {
    std::vector<std::byte> names;
    ByteWriter nw(names);
    nw.put_span(std::span<const std::uint32_t>(offsets));
    nw.put_bytes(chars.data(), chars.size());
    section(w, table, SectionId::clip_names, std::span<const std::byte>(names));
  }
  section(w, table, SectionId::features, std::span<const double>(c.features));
  section(w, table, SectionId::cf, std::span<const double>(c.cf));
  section(w, table, SectionId::clip_rank, std::span<const std::uint32_t>(c.clip_rank));
  section(w, table, SectionId::frame, std::span<const std::int64_t>(c.frame));
  section(w, table, SectionId::arm, std::span<const double>(c.arm));
  section(w, table, SectionId::hand, std::span<const double>(c.hand));
  section(w, table, SectionId::has_keypoints, std::span<const std::uint8_t>(c.has_keypoints));
  section(w, table, SectionId::keypoints, std::span<const double>(c.keypoints));
  {
    std::vector<std::byte> idx;
    ByteWriter iw(idx);
    iw.put<std::uint32_t>(static_cast<std::uint32_t>(c.parts.size()));
    iw.put<std::uint32_t>(0);
    for (const IndexPart& p : c.parts) {
      iw.put<std::uint32_t>(p.role);
      iw.put<std::uint32_t>(static_cast<std::uint32_t>(p.kind));
      p.index.serialize(iw);
    }
    section(w, table, SectionId::index, std::span<const std::byte>(idx));
  }
  section(w, table, SectionId::context, std::span<const double>(c.context));
  {
    const BlendParams& b = c.params.blend;
    const detail::MethodRecord r{static_cast<std::uint32_t>(c.params.method), b.arm_candidates, b.neighbours, 0,
                                 b.distance_scale_m, b.approach_scale_mps, b.size_scale_m, b.distance_cap_m,
                                 b.softening, b.follow_margin, b.search_eps};
    section(w, table, SectionId::method, std::span<const detail::MethodRecord>(&r, 1));
  }
  section(w, table, SectionId::clip_order, std::span<const std::uint32_t>(c.clip_order));
  for (SectionEntry& e : table) e.checksum = hash64(out.data() + e.offset, e.bytes);

  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.format_version = kFormatVersion;
  h.header_bytes = sizeof(FileHeader);
  h.file_bytes = out.size();
  h.tag_count = c.cf.size();
  h.clip_count = static_cast<std::uint32_t>(c.clip_names.size());
  h.hand_angles = c.hand_angles;
  h.section_count = kSectionCount;
  h.has_keypoints = c.keypoints.empty() ? 0 : 1;
  put_params(h, c.params);
  h.tree_version = tree_version(h, table);
  h.header_checksum = header_checksum(h, table);
  std::memcpy(out.data(), &h, sizeof h);
  std::memcpy(out.data() + sizeof h, table.data(), table.size() * sizeof(SectionEntry));
  return out;
}

}  // namespace detail

namespace {

core::Error file_error(const MoveTree::Impl& m, std::size_t offset, const std::string& what) {
  return core::make_error(m.name + ": offset " + std::to_string(offset) + ": " + what);
}

const char* section_name(std::uint32_t id) {
  static const char* names[] = {"?", "clip names", "features", "cf", "clip ranks", "frames", "arm components",
                                "hands", "keypoint flags", "keypoints", "KD index", "context", "method", "clip order"};
  return id < std::size(names) ? names[id] : "?";
}

core::Status check_header(const MoveTree::Impl& m, const FileHeader& h, std::span<const SectionEntry> table) {
  if (h.header_checksum != header_checksum(h, table)) return file_error(m, offsetof(FileHeader, header_checksum),
                                                                         "header checksum mismatch");
  if (h.tag_count > 0xFFFFFFF0ull) return file_error(m, offsetof(FileHeader, tag_count), "too many tags");
  if (h.hand_angles > 64) return file_error(m, offsetof(FileHeader, hand_angles), "implausible hand size");
  return core::ok_status();
}

// Expected byte size of each fixed-layout section.
std::uint64_t expected_bytes(const FileHeader& h, SectionId id) {
  const std::uint64_t n = h.tag_count;
  switch (id) {
    case SectionId::features: case SectionId::arm: return n * kFeatureDims * 8;
    case SectionId::cf: case SectionId::frame: return n * 8;
    case SectionId::clip_rank: return n * 4;
    case SectionId::hand: return n * h.hand_angles * 8;
    case SectionId::has_keypoints: return n;
    case SectionId::keypoints: return h.has_keypoints ? n * kKeypoints * 3 * 8 : 0;
    case SectionId::method: return sizeof(detail::MethodRecord);
    case SectionId::clip_order: return n * 4;
    default: return ~std::uint64_t{0};  // variable
  }
}

bool bulk(SectionId id) {
  return id == SectionId::features || id == SectionId::arm || id == SectionId::hand || id == SectionId::keypoints;
}

// A section's checksum. A tree loaded from a file has its bulk sections read with pread, 1 MiB at a time, rather
// than through the mapping: hashing them there would map every page of them (the page cache's large folios) and
// lift graspd's resident size by the file's size, which is what reading tags with pread avoids.
core::Result<std::uint64_t> section_hash(const MoveTree::Impl& m, const SectionEntry& s) {
  if (!m.file || m.file->fd < 0 || !bulk(static_cast<SectionId>(s.id))) {
    return detail::hash64(m.bytes.data() + s.offset, s.bytes);
  }
  detail::Hash64Stream h;
  std::vector<std::byte> buf(std::min<std::size_t>(s.bytes, std::size_t{1} << 20));
  for (std::size_t done = 0; done < s.bytes;) {
    const std::size_t want = std::min(buf.size(), static_cast<std::size_t>(s.bytes) - done);
    const ssize_t got = ::pread(m.file->fd, buf.data(), want, static_cast<off_t>(s.offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      return file_error(m, s.offset + done, std::string("section '") + section_name(s.id) + "': read: " +
                                                (got < 0 ? std::strerror(errno) : "the file ended"));
    }
    h.update(buf.data(), static_cast<std::size_t>(got));
    done += static_cast<std::size_t>(got);
  }
  return h.value();
}

core::Status check_sections(MoveTree::Impl& m, const FileHeader& h, std::span<const SectionEntry> table,
                            Verify verify) {
  const std::size_t table_at = sizeof(FileHeader);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const SectionEntry& s = table[i];
    const std::size_t at = table_at + i * sizeof(SectionEntry);
    if (s.id != i + 1) return file_error(m, at, "section table entry " + std::to_string(i) + " out of order");
    if (s.offset % 8 != 0 || s.offset > m.bytes.size() || s.bytes > m.bytes.size() - s.offset) {
      return file_error(m, at, std::string("section '") + section_name(s.id) + "' lies outside the file (" +
                                   std::to_string(m.bytes.size()) + " bytes)");
    }
    const std::uint64_t want = expected_bytes(h, static_cast<SectionId>(s.id));
    if (want != ~std::uint64_t{0} && want != s.bytes) {
      return file_error(m, s.offset, std::string("section '") + section_name(s.id) + "' has " +
                                         std::to_string(s.bytes) + " bytes, expected " + std::to_string(want));
    }
    if (verify == Verify::full || !bulk(static_cast<SectionId>(s.id))) {
      auto sum = section_hash(m, s);
      if (!sum) return sum.error();
      if (*sum != s.checksum) {
        return file_error(m, s.offset, std::string("section '") + section_name(s.id) + "' checksum mismatch");
      }
    }
  }
  return core::ok_status();
}

template <class T>
std::span<const T> view(const MoveTree::Impl& m, const SectionEntry& s) {
  return {reinterpret_cast<const T*>(m.bytes.data() + s.offset), s.bytes / sizeof(T)};
}

core::Status parse_clip_names(MoveTree::Impl& m, const SectionEntry& s, std::size_t ranks_at) {
  ByteReader in(m.bytes.subspan(s.offset, s.bytes), s.offset);
  if (!in.view(std::size_t{m.clips} + 1, m.clip_offsets)) return file_error(m, in.failed_at(), "clip names truncated");
  const std::size_t chars = s.bytes - m.clip_offsets.size_bytes();
  for (std::size_t i = 0; i < m.clips; ++i) {
    if (m.clip_offsets[i] > m.clip_offsets[i + 1] || m.clip_offsets[i + 1] > chars) {
      return file_error(m, s.offset + 4 * (i + 1), "clip name offset out of range");
    }
  }
  m.clip_chars = {reinterpret_cast<const char*>(m.bytes.data() + s.offset + m.clip_offsets.size_bytes()), chars};
  for (std::size_t i = 0; i < m.clip_rank.size(); ++i) {
    if (m.clip_rank[i] >= m.clips) return file_error(m, ranks_at + i * 4, "clip rank of tag " + std::to_string(i) + " out of range");
  }
  return core::ok_status();
}

core::Status parse_index(MoveTree::Impl& m, const SectionEntry& s) {
  ByteReader in(m.bytes.subspan(s.offset, s.bytes), s.offset);
  std::uint32_t count = 0, pad = 0;
  if (!in.get(count) || !in.get(pad)) return file_error(m, in.failed_at(), "KD index section truncated");
  if (count > 16 + m.n) return file_error(m, s.offset, "too many KD indexes");
  for (std::uint32_t i = 0; i < count; ++i) {
    detail::IndexPart p;
    std::uint32_t kind = 0;
    const std::size_t at = in.offset();
    if (!in.get(p.role) || !in.get(kind)) return file_error(m, in.failed_at(), "KD index entry truncated");
    const bool ok = (p.role == 0 && kind == 0) || (p.role == detail::kBlockRole && kind == 3) ||
                    (p.role >= 1 && p.role <= kZoneCount && (kind == 1 || kind == 2));
    if (!ok) return file_error(m, at, "bad KD index role");
    p.kind = static_cast<detail::PartKind>(kind);
    auto idx = detail::KdIndex::parse(in, m.features.data(), m.n);
    if (!idx) return core::make_error(m.name + ": " + idx.error().message);
    p.index = std::move(idx.value());
    m.parts.push_back(std::move(p));
  }
  for (const detail::IndexPart& p : m.parts) {
    if (p.role == 0) {
      m.all = &p.index;
      continue;
    }
    if (p.role == detail::kBlockRole) {
      if (p.index.begin() != (m.blocks.empty() ? 0 : m.blocks.back()->end()) || p.index.begin() == p.index.end()) {
        return file_error(m, s.offset, "cf blocks are not consecutive");
      }
      m.blocks.push_back(&p.index);
      continue;
    }
    detail::BandView& b = m.bands[p.role - 1];
    b.in_band = p.kind == detail::PartKind::band;
    b.parts.push_back(&p.index);
    const CfBand& band = m.params.bands.of(static_cast<Zone>(p.role - 1));
    b.gap = p.index.begin() < p.index.end() ? band_gap(m.cf[p.index.begin()], band) : 0.0;
  }
  if (m.n > 0 && (!m.all || m.all->begin() != 0 || m.all->end() != m.n)) return file_error(m, s.offset, "no index over all tags");
  if (m.n > 0 && (m.blocks.empty() || m.blocks.back()->end() != m.n)) return file_error(m, s.offset, "cf blocks do not cover the tags");
  for (int z = 0; z < kZoneCount; ++z) {
    detail::BandView& b = m.bands[z];
    if (m.n > 0 && (b.parts.empty() || b.parts.size() > 2)) return file_error(m, s.offset, "a band has no index");
    const CfBand& band = m.params.bands.of(static_cast<Zone>(z));
    b.begin = static_cast<std::uint32_t>(std::lower_bound(m.cf.begin(), m.cf.end(), band.lo) - m.cf.begin());
    b.end = std::max(b.begin, static_cast<std::uint32_t>(std::upper_bound(m.cf.begin(), m.cf.end(), band.hi) - m.cf.begin()));
  }
  return core::ok_status();
}

}  // namespace

core::Status parse_tree(MoveTree::Impl& m, Verify verify) {
  ByteReader in(m.bytes, 0);
  FileHeader h{};
  if (m.bytes.empty()) return file_error(m, 0, "empty file, not a tree");
  if (!in.get(h)) return file_error(m, m.bytes.size(), "truncated header (" + std::to_string(m.bytes.size()) + " bytes)");
  if (std::memcmp(h.magic, detail::kMagic, sizeof h.magic) != 0) return file_error(m, 0, "not a graspd tree file (bad magic)");
  if (h.format_version != detail::kFormatVersion && h.format_version != detail::kFormatVersionV1) {
    return file_error(m, 8, "tree format version " + std::to_string(h.format_version) + ", this build reads " +
                                std::to_string(detail::kFormatVersionV1) + " and " + std::to_string(detail::kFormatVersion));
  }
  const std::uint32_t sections = h.format_version == detail::kFormatVersionV1 ? detail::kSectionCountV1 : detail::kSectionCount;
  if (h.header_bytes != sizeof(FileHeader) || h.section_count != sections) {
    return file_error(m, 12, "unexpected header size or section count");
  }
  if (h.file_bytes != m.bytes.size()) {
    return file_error(m, std::min<std::uint64_t>(h.file_bytes, m.bytes.size()),
                      (h.file_bytes > m.bytes.size() ? "truncated: header says " : "trailing bytes: header says ") +
                          std::to_string(h.file_bytes) + " bytes, file has " + std::to_string(m.bytes.size()));
  }
  std::span<const SectionEntry> table;
  if (!in.view(sections, table)) return file_error(m, in.failed_at(), "truncated section table");
  if (auto st = check_header(m, h, table); !st) return st;
  if (auto st = check_sections(m, h, table, verify); !st) return st;
  m.params = get_params(h);
  m.version = h.tree_version;
  m.n = h.tag_count;
  m.clips = h.clip_count;
  m.hand_angles = h.hand_angles;
  m.keypoints = h.has_keypoints != 0;
  auto sec = [&](SectionId id) -> const SectionEntry& { return table[static_cast<std::uint32_t>(id) - 1]; };
  m.features = view<double>(m, sec(SectionId::features));
  m.cf = view<double>(m, sec(SectionId::cf));
  m.clip_rank = view<std::uint32_t>(m, sec(SectionId::clip_rank));
  m.frame = view<std::int64_t>(m, sec(SectionId::frame));
  m.arm = view<double>(m, sec(SectionId::arm));
  m.hand = view<double>(m, sec(SectionId::hand));
  m.has_kp = view<std::uint8_t>(m, sec(SectionId::has_keypoints));
  m.kp = view<double>(m, sec(SectionId::keypoints));
  m.format_version = h.format_version;
  if (sections == detail::kSectionCount) {
    const SectionEntry& ctx = sec(SectionId::context);
    if (ctx.bytes != 0 && ctx.bytes != m.n * detail::kContextValues * 8) {
      return file_error(m, ctx.offset, "section 'context' has " + std::to_string(ctx.bytes) + " bytes, expected 0 or " +
                                           std::to_string(m.n * detail::kContextValues * 8));
    }
    m.context = view<double>(m, ctx);
    detail::MethodRecord r{};
    std::memcpy(&r, m.bytes.data() + sec(SectionId::method).offset, sizeof r);
    if (r.method > static_cast<std::uint32_t>(MatchMethod::blend)) {
      return file_error(m, sec(SectionId::method).offset, "unknown method " + std::to_string(r.method));
    }
    m.params.method = static_cast<MatchMethod>(r.method);
    m.params.blend = {r.arm_candidates, r.neighbours, r.distance_scale_m, r.approach_scale_mps, r.size_scale_m,
                      r.distance_cap_m, r.softening, r.follow_margin, r.search_eps};
    if (auto st = check_blend(m.params.blend); !st) return file_error(m, sec(SectionId::method).offset, st.error().message);
    m.clip_order = view<std::uint32_t>(m, sec(SectionId::clip_order));
  }
  if (auto st = parse_clip_names(m, sec(SectionId::clip_names), sec(SectionId::clip_rank).offset); !st) return st;
  if (!m.clip_order.empty()) {
    const std::size_t at = sec(SectionId::clip_order).offset;
    m.clip_position.assign(m.n, 0xFFFFFFFFu);
    for (std::size_t i = 0; i < m.n; ++i) {
      const std::uint32_t t = m.clip_order[i];
      const bool ordered = i == 0 || m.clip_rank[m.clip_order[i - 1]] < m.clip_rank[t] ||
                           (m.clip_rank[m.clip_order[i - 1]] == m.clip_rank[t] && m.frame[m.clip_order[i - 1]] < m.frame[t]);
      if (t >= m.n || m.clip_position[t] != 0xFFFFFFFFu || !ordered) {
        return file_error(m, at + 4 * i, "clip order is not the tags in (clip, frame) order");
      }
      m.clip_position[t] = static_cast<std::uint32_t>(i);
    }
  }
  return parse_index(m, sec(SectionId::index));
}

namespace {

struct Mapping {
  void* base = nullptr;
  std::size_t size = 0;
  ~Mapping() {
    if (base) munmap(base, size);
  }
};

core::Error sys_error(const std::string& path, const std::string& step) {
  const int e = errno;
  return core::make_error(path + ": " + step + ": " + std::strerror(e), e);
}

// After parsing, the KD index lives on the heap, the keypoint flags are copied and the per-tag payloads are read
// with pread: the pages that checking them faulted in are given back, so the process keeps only what queries
// touch (features, cf, ranks, frames, clip names). A later touch would fault them in again from the file; nothing
// does.
void release_copied_sections(MoveTree::Impl& m) {
  if (m.bytes.empty()) return;
  // The flags sit between the hands and the keypoints: reading them through the mapping would map the page
  // cache's (up to 2 MiB) folio round them, payload and all. A copy costs a byte a tag.
  m.has_kp_copy.assign(m.has_kp.begin(), m.has_kp.end());
  m.has_kp = m.has_kp_copy;
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const auto* table = reinterpret_cast<const SectionEntry*>(m.bytes.data() + sizeof(FileHeader));
  for (SectionId id : {SectionId::arm, SectionId::hand, SectionId::has_keypoints, SectionId::keypoints, SectionId::index}) {
    const SectionEntry& e = table[static_cast<std::uint32_t>(id) - 1];
    const std::size_t from = (e.offset + page - 1) / page * page;  // whole pages inside the section only
    const std::size_t to = (e.offset + e.bytes) / page * page;
    if (to > from) (void)::madvise(const_cast<std::byte*>(m.bytes.data()) + from, to - from, MADV_DONTNEED);
  }
}

}  // namespace

detail::TreeFile::~TreeFile() {
  if (fd >= 0) ::close(fd);
}

core::Status MoveTree::Impl::read_rows(std::span<const double> section, std::size_t first, std::size_t count,
                                       double* out, const char* what, std::uint32_t tag) const {
  const std::size_t want = count * sizeof(double);
  const auto at = static_cast<std::size_t>(reinterpret_cast<const std::byte*>(section.data() + first) - bytes.data());
  if (!file) {
    std::memcpy(out, bytes.data() + at, want);
    return core::ok_status();
  }
  auto* dst = reinterpret_cast<char*>(out);
  std::size_t got = 0;
  while (got < want) {
    const ssize_t r = ::pread(file->fd, dst + got, want - got, static_cast<off_t>(at + got));
    if (r < 0 && errno == EINTR) continue;
    const std::string where = name + ": offset " + std::to_string(at + got) + ": reading the " + what + " of tag " +
                              std::to_string(tag);
    if (r < 0) return sys_error(where, "pread");
    if (r == 0) return core::make_error(where + ": the file ends there (" + std::to_string(bytes.size()) +
                                        " bytes when loaded: truncated since?)");
    got += static_cast<std::size_t>(r);
  }
  return core::ok_status();
}

core::Result<MoveTree> MoveTree::load(const std::string& path, Verify verify) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return sys_error(path, "open");
  return load_fd(fd, path, verify);
}

core::Result<MoveTree> MoveTree::load_fd(int fd, const std::string& path, Verify verify) {
  struct stat st{};
  if (fstat(fd, &st) != 0) {
    auto e = sys_error(path, "stat");
    ::close(fd);
    return e;
  }
  auto map = std::make_shared<Mapping>();
  map->size = static_cast<std::size_t>(st.st_size);
  if (map->size > 0) {
    void* p = mmap(nullptr, map->size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      auto e = sys_error(path, "mmap");
      ::close(fd);
      return e;
    }
    map->base = p;
  }
  auto file = std::make_shared<detail::TreeFile>();
  file->fd = fd;  // kept open: the per-tag payloads are read with pread, not through the mapping
  MoveTree t;
  t.impl_->name = path;
  t.impl_->bytes = {static_cast<const std::byte*>(map->base), map->size};
  t.impl_->owner = map;
  t.impl_->file = file;
  if (auto s = parse_tree(*t.impl_, verify); !s) return s.error();
  release_copied_sections(*t.impl_);
  return t;
}

core::Result<MoveTree> MoveTree::from_bytes(std::vector<std::byte> bytes, const std::string& name, Verify verify) {
  auto owned = std::make_shared<std::vector<std::byte>>(std::move(bytes));
  MoveTree t;
  t.impl_->name = name;
  t.impl_->bytes = {owned->data(), owned->size()};
  t.impl_->owner = owned;
  if (auto s = parse_tree(*t.impl_, verify); !s) return s.error();
  return t;
}

core::Status MoveTree::save(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return sys_error(tmp, "open for writing");
    out.write(reinterpret_cast<const char*>(impl_->bytes.data()), static_cast<std::streamsize>(impl_->bytes.size()));
    out.flush();
    if (!out) return sys_error(tmp, "write");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return sys_error(path, "rename from " + tmp);
  return core::ok_status();
}

std::span<const std::byte> MoveTree::bytes() const { return impl_->bytes; }

}  // namespace graspd::matcher
