// CRC32C (Castagnoli, reflected polynomial 0x82F63B78), table-driven; checks every clip chunk.
#pragma once

#include <cstdint>
#include <span>

namespace graspd::recorder {

// Continues a CRC: crc32c_update(crc32c_update(0, a), b) == crc32c(a ++ b).
std::uint32_t crc32c_update(std::uint32_t crc, std::span<const std::uint8_t> bytes);

inline std::uint32_t crc32c(std::span<const std::uint8_t> bytes) { return crc32c_update(0, bytes); }

}  // namespace graspd::recorder
