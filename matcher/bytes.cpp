// The tree file's content hash.
#include "matcher/bytes.hpp"

#include <algorithm>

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

namespace {
constexpr std::uint64_t kSeed = 0x9E3779B97F4A7C15ull;  // Hash64's initial state
}  // namespace

// The same steps as one Hash64::update from the initial state: the 32-byte blocks go through the four lanes as
// they come; the last < 32 bytes wait in carry_ until value() folds the lanes and takes them as words and a tail.
Hash64Stream::Hash64Stream() : lane_{kSeed, kSeed ^ kMul1, kSeed ^ kMul2, ~kSeed}, carry_{} {}

void Hash64Stream::block(const unsigned char* b) {
  std::uint64_t w[4];
  std::memcpy(w, b, 32);
  for (int k = 0; k < 4; ++k) lane_[k] = mix(lane_[k], w[k]);
}

void Hash64Stream::update(const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  length_ += n;
  if (carried_ > 0) {
    const std::size_t take = std::min(n, sizeof carry_ - carried_);
    std::memcpy(carry_ + carried_, b, take);
    carried_ += take;
    b += take;
    n -= take;
    if (carried_ < sizeof carry_) return;
    block(carry_);
    carried_ = 0;
  }
  for (; n >= 32; b += 32, n -= 32) block(b);
  std::memcpy(carry_, b, n);
  carried_ = n;
}

std::uint64_t Hash64Stream::value() const {
  std::uint64_t h = mix(mix(mix(mix(kSeed, lane_[0]), lane_[1]), lane_[2]), lane_[3]);
  std::size_t i = 0;
  for (; i + 8 <= carried_; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, carry_ + i, 8);
    h = mix(h, w);
  }
  if (i < carried_) {
    std::uint64_t w = 0;
    std::memcpy(&w, carry_ + i, carried_ - i);
    h = mix(h, w ^ (std::uint64_t{carried_ - i} << 56));
  }
  h = mix(h, length_);
  h ^= h >> 33;
  h *= kMul1;
  h ^= h >> 29;
  return h;
}

}  // namespace graspd::matcher::detail
