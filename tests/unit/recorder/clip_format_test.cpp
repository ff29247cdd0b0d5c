// The clip container: layout, and a walker that stops at the first bad chunk and names its offset.
#include "recorder/clip_format.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "recorder/crc32c.hpp"

namespace graspd::recorder {
namespace {

std::vector<std::uint8_t> payload(const std::string& s) { return {s.begin(), s.end()}; }

// preamble, header "H", raw "rr", frame "fff", footer "F", trailer
std::vector<std::uint8_t> tiny_file(std::vector<std::uint64_t>* offsets = nullptr) {
  std::vector<std::uint8_t> f;
  append_preamble(f);
  const auto add = [&](ChunkType t, const std::string& p) {
    if (offsets) offsets->push_back(f.size());
    append_chunk(f, t, payload(p));
  };
  add(ChunkType::header, "H");
  add(ChunkType::raw, "rr");
  add(ChunkType::frame, "fff");
  const std::uint64_t footer = f.size();
  add(ChunkType::footer, "F");
  append_trailer(f, footer);
  return f;
}

TEST(ClipFormat, ChunkLayoutIsLengthTypePayloadCrc) {
  std::vector<std::uint8_t> out;
  append_chunk(out, ChunkType::frame, payload("abc"));
  ASSERT_EQ(out.size(), 3 + kChunkOverhead);
  EXPECT_EQ(load_u32_le(out.data()), 3u);
  EXPECT_EQ(out[4], 3u);
  EXPECT_EQ(std::string(out.begin() + 5, out.begin() + 8), "abc");
  const std::vector<std::uint8_t> covered(out.begin() + 4, out.begin() + 8);
  EXPECT_EQ(load_u32_le(out.data() + 8), crc32c(covered));
}

TEST(ClipFormat, PreambleIsMagicVersionFlags) {
  std::vector<std::uint8_t> out;
  append_preamble(out);
  ASSERT_EQ(out.size(), kPreambleSize);
  EXPECT_EQ(std::string(out.begin(), out.begin() + 8), "GRASPCLP");
  EXPECT_EQ(load_u32_le(out.data() + 8), kContainerVersion);
  EXPECT_EQ(load_u32_le(out.data() + 12), 0u);
}

TEST(ClipFormat, ReaderWalksEveryChunkAndTheTrailer) {
  std::vector<std::uint64_t> offsets;
  const auto f = tiny_file(&offsets);
  ChunkReader r(f);
  std::vector<ChunkType> types;
  while (auto c = r.next()) {
    EXPECT_EQ(c->offset, offsets[types.size()]);
    types.push_back(c->type);
  }
  EXPECT_EQ(types, (std::vector<ChunkType>{ChunkType::header, ChunkType::raw, ChunkType::frame, ChunkType::footer}));
  EXPECT_EQ(r.end(), ScanEnd::footer);
  EXPECT_FALSE(r.bad());
  ASSERT_TRUE(find_footer(f));
  EXPECT_EQ(find_footer(f)->offset, offsets.back());
}

TEST(ClipFormat, FileWithoutFooterEndsCleanly) {
  std::vector<std::uint64_t> offsets;
  auto f = tiny_file(&offsets);
  f.resize(offsets.back());  // cut exactly before the footer
  ChunkReader r(f);
  int n = 0;
  while (r.next()) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_EQ(r.end(), ScanEnd::end_of_data);
  EXPECT_EQ(r.good_end(), offsets.back());
  EXPECT_FALSE(find_footer(f));
}

TEST(ClipFormat, LengthPastTheCapIsBadAtItsOffset) {
  std::vector<std::uint8_t> f;
  append_preamble(f);
  store_u32_le(f, kMaxChunkPayload + 1);
  f.push_back(2);
  f.resize(f.size() + 64, 0);
  ChunkReader r(f);
  EXPECT_FALSE(r.next());
  ASSERT_TRUE(r.bad());
  EXPECT_EQ(r.bad()->offset, kPreambleSize);
  EXPECT_NE(r.bad()->reason.find("cap"), std::string::npos) << r.bad()->reason;
}

TEST(ClipFormat, UnknownTypeAndBadPreambleAreNamed) {
  std::vector<std::uint8_t> f;
  append_preamble(f);
  append_chunk(f, ChunkType::raw, payload("x"));
  f[kPreambleSize + 4] = 0x42;
  ChunkReader r(f);
  EXPECT_FALSE(r.next());
  ASSERT_TRUE(r.bad());
  EXPECT_NE(r.bad()->reason.find("unknown chunk type 66"), std::string::npos) << r.bad()->reason;

  auto g = tiny_file();
  g[9] = 7;  // version
  ChunkReader rv(g);
  EXPECT_FALSE(rv.next());
  EXPECT_NE(rv.bad()->reason.find("version"), std::string::npos);
  EXPECT_EQ(rv.bad()->offset, 0u);
}

TEST(ClipFormat, EveryTruncationStopsAtTheCutChunk) {
  std::vector<std::uint64_t> offsets;
  const auto full = tiny_file(&offsets);
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const std::vector<std::uint8_t> f(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut));
    ChunkReader r(f);
    std::size_t n = 0;
    while (r.next()) ++n;
    ASSERT_NE(r.end(), ScanEnd::footer) << "cut " << cut;
    ASSERT_NE(r.end(), ScanEnd::running) << "cut " << cut;
    std::size_t whole = 0;  // chunks that end at or before the cut
    while (whole < offsets.size() && offsets[whole] + kChunkOverhead + (whole == 2 ? 3 : whole == 1 ? 2 : 1) <= cut) {
      ++whole;
    }
    EXPECT_EQ(n, whole) << "cut " << cut;
    if (r.end() == ScanEnd::bad && cut >= kPreambleSize) {
      EXPECT_EQ(r.bad()->offset, r.good_end()) << "cut " << cut;
      EXPECT_LE(r.bad()->offset, cut);
    }
  }
}

TEST(ClipFormat, EverySingleBitFlipIsReportedAtItsChunk) {
  std::vector<std::uint64_t> offsets;
  const auto good = tiny_file(&offsets);
  const std::uint64_t trailer = good.size() - kTrailerSize;
  for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
    auto f = good;
    const std::size_t at = bit / 8;
    f[at] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    ChunkReader r(f);
    while (r.next()) {
    }
    ASSERT_EQ(r.end(), ScanEnd::bad) << "flip at byte " << at;
    std::uint64_t region = 0;  // preamble
    if (at >= trailer) {
      region = trailer;
    } else {
      for (auto o : offsets) {
        if (at >= o) region = o;
      }
    }
    EXPECT_EQ(r.bad()->offset, region) << "flip at byte " << at << ": " << r.bad()->reason;
  }
}

}  // namespace
}  // namespace graspd::recorder
