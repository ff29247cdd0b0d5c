// Hash64Stream: a byte run hashed in pieces of any size gives hash64 of the whole run (the tree file's bulk
// sections are checked that way, read with pread in 1 MiB chunks).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "matcher/bytes.hpp"

namespace graspd::matcher::detail {
namespace {

std::vector<unsigned char> random_bytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<unsigned char> v(n);
  for (auto& b : v) b = static_cast<unsigned char>(rng());
  return v;
}

TEST(Hash64Stream, AnySplitGivesTheOneShotHash) {
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 31u, 32u, 33u, 63u, 64u, 65u, 1000u, 4099u, 70000u}) {
    const auto bytes = random_bytes(n, static_cast<std::uint32_t>(n) + 1);
    const std::uint64_t want = hash64(bytes.data(), bytes.size());
    for (std::size_t piece : {1u, 3u, 8u, 31u, 32u, 33u, 100u, 4096u, 100000u}) {
      Hash64Stream h;
      for (std::size_t at = 0; at < n; at += piece) h.update(bytes.data() + at, std::min(piece, n - at));
      EXPECT_EQ(h.value(), want) << n << " bytes in pieces of " << piece;
    }
  }
}

TEST(Hash64Stream, EveryByteCounts) {
  auto bytes = random_bytes(5000, 7);
  const std::uint64_t good = hash64(bytes.data(), bytes.size());
  for (std::size_t at : {0u, 31u, 32u, 4990u, 4999u}) {
    bytes[at] ^= 0x01;
    Hash64Stream h;
    h.update(bytes.data(), 1234);
    h.update(bytes.data() + 1234, bytes.size() - 1234);
    EXPECT_NE(h.value(), good) << at;
    bytes[at] ^= 0x01;
  }
}

}  // namespace
}  // namespace graspd::matcher::detail
