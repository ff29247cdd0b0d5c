// The tree file's content hash.
#include "matcher/bytes.hpp"

namespace graspd::matcher::detail {

namespace {
constexpr std::uint64_t kMul1 = 0xC2B2AE3D27D4EB4Full;
constexpr std::uint64_t kMul2 = 0x9E3779B185EBCA87ull;
inline std::uint64_t mix(std::uint64_t h, std::uint64_t w) { return std::rotl(h ^ (w * kMul1), 29) * kMul2; }
}  // namespace

void Hash64::update(const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  // Four independent lanes over 32-byte strides (so the multiplies overlap), folded into the running state.
  std::uint64_t lane[4] = {h_, h_ ^ kMul1, h_ ^ kMul2, ~h_};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    std::uint64_t w[4];
    std::memcpy(w, b + i, 32);
    lane[0] = mix(lane[0], w[0]);
    lane[1] = mix(lane[1], w[1]);
    lane[2] = mix(lane[2], w[2]);
    lane[3] = mix(lane[3], w[3]);
  }
  std::uint64_t h = mix(mix(mix(mix(h_, lane[0]), lane[1]), lane[2]), lane[3]);
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, b + i, 8);
    h = mix(h, w);
  }
  if (i < n) {
    std::uint64_t w = 0;
    std::memcpy(&w, b + i, n - i);
    h = mix(h, w ^ (std::uint64_t{n - i} << 56));
  }
  h_ = h;
  length_ += n;
}

std::uint64_t Hash64::value() const {
  std::uint64_t h = mix(h_, length_);
  h ^= h >> 33;
  h *= kMul1;
  h ^= h >> 29;
  return h;
}

std::uint64_t hash64(const void* p, std::size_t n) {
  Hash64 h;
  h.update(p, n);
  return h.value();
}

}  // namespace graspd::matcher::detail
