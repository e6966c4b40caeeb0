#include "components/common/core/payload.h"

namespace ralc::common {
namespace {

std::uint64_t Next(std::uint64_t& s) {
  s ^= s << 13;
  s ^= s >> 7;
  s ^= s << 17;
  return s;
}

std::uint64_t Seed(std::uint64_t seq) { return seq * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull; }

}  // namespace

std::uint32_t Fnv1a32(const std::uint8_t* data, std::size_t size) {
  std::uint32_t h = 2166136261u;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 16777619u;
  }
  return h;
}

std::vector<std::uint8_t> MakeTestPayload(std::uint64_t seq, std::size_t size) {
  std::vector<std::uint8_t> out(size);
  std::uint64_t s = Seed(seq);
  for (std::size_t i = 0; i < size; ++i) out[i] = static_cast<std::uint8_t>(Next(s) >> 56);
  return out;
}

bool CheckTestPayload(std::uint64_t seq, const std::vector<std::uint8_t>& data) {
  std::uint64_t s = Seed(seq);
  for (const std::uint8_t b : data) {
    if (b != static_cast<std::uint8_t>(Next(s) >> 56)) return false;
  }
  return true;
}

}  // namespace ralc::common
