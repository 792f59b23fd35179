// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, init and final xor 0xFFFFFFFF), the
// checksum of iSCSI, ext4 and SSE4.2's crc32 instruction. crc32c("123456789") = 0xE3069283.
// It detects every error burst up to 32 bits long, so every single-byte change of a file.
#pragma once
#include <cstddef>
#include <cstdint>

namespace graspd {

// Extends crc (the value returned for the bytes before data; 0 to start) over n bytes.
uint32_t crc32c(const void* data, size_t n, uint32_t crc = 0);

}  // namespace graspd
