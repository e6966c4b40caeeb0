#pragma once

#include <cstdint>
#include <vector>

namespace ralc::common {

// FNV-1a 32-bit hash of a byte buffer.
std::uint32_t Fnv1a32(const std::uint8_t* data, std::size_t size);

// Deterministic test content for message `seq` (xorshift bytes seeded by seq), so that a receiver can check
// that a payload arrived intact without a copy of what was sent.
std::vector<std::uint8_t> MakeTestPayload(std::uint64_t seq, std::size_t size);

// True when `data` is exactly MakeTestPayload(seq, data.size()).
bool CheckTestPayload(std::uint64_t seq, const std::vector<std::uint8_t>& data);

}  // namespace ralc::common
