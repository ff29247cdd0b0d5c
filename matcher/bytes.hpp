// Little helpers to write and read the tree file's binary layout with bounds checks that report offsets.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace graspd::matcher::detail {

static_assert(std::endian::native == std::endian::little, "the tree file is little-endian");

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::byte>& out) : out_(out) {}
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put_bytes(&v, sizeof(T));
  }
  template <class T>
  void put_span(std::span<const T> v) { put_bytes(v.data(), v.size_bytes()); }
  void put_bytes(const void* p, std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + n);
    if (n != 0) std::memcpy(out_.data() + at, p, n);
  }
  void align(std::size_t a) { out_.resize((out_.size() + a - 1) / a * a); }
  std::size_t size() const { return out_.size(); }

 private:
  std::vector<std::byte>& out_;
};

// Reads from [base, base + size) of a file; every read is bounds-checked and failures keep the offset.
class ByteReader {
 public:
  ByteReader(std::span<const std::byte> bytes, std::size_t file_offset)
      : bytes_(bytes), file_offset_(file_offset) {}
  template <class T>
  bool get(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (bytes_.size() - pos_ < sizeof(T)) return fail(sizeof(T));
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  // A view of n elements of T in place (the caller made sure of alignment).
  template <class T>
  bool view(std::size_t n, std::span<const T>& v) {
    if (n > (bytes_.size() - pos_) / sizeof(T)) return fail(n * sizeof(T));
    v = {reinterpret_cast<const T*>(bytes_.data() + pos_), n};
    pos_ += n * sizeof(T);
    return true;
  }
  void align(std::size_t a) { pos_ = std::min(bytes_.size(), (pos_ + a - 1) / a * a); }
  std::size_t offset() const { return file_offset_ + pos_; }  // offset in the file of the next byte
  std::size_t failed_at() const { return failed_at_; }
  std::size_t wanted() const { return wanted_; }

 private:
  bool fail(std::size_t n) {
    failed_at_ = offset();
    wanted_ = n;
    return false;
  }
  std::span<const std::byte> bytes_;
  std::size_t file_offset_ = 0;
  std::size_t pos_ = 0;
  std::size_t failed_at_ = 0;
  std::size_t wanted_ = 0;
};

// 64-bit content hash (multiply–rotate over 8-byte words), used for section checksums and the tree version.
class Hash64 {
 public:
  void update(const void* p, std::size_t n);
  std::uint64_t value() const;

 private:
  std::uint64_t h_ = 0x9E3779B97F4A7C15ull;
  std::uint64_t length_ = 0;
};

std::uint64_t hash64(const void* p, std::size_t n);

// hash64 of a byte run given in pieces of any size (a section read with pread in chunks): value() equals hash64
// over the concatenation. (Hash64::update is not chunk-invariant: each call folds its lanes.)
class Hash64Stream {
 public:
  Hash64Stream();
  void update(const void* p, std::size_t n);
  std::uint64_t value() const;

 private:
  void block(const unsigned char* b);
  std::uint64_t lane_[4];
  unsigned char carry_[32];
  std::size_t carried_ = 0;
  std::uint64_t length_ = 0;
};

}  // namespace graspd::matcher::detail
