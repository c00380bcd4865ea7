#include "binary.h"

namespace canyon::gnss::binary {
namespace {

constexpr std::uint32_t kCrc24qPolynomial = 0x1864CFB;  // x^24 + x^23 + x^18 + ... + 1

// Byte-wise table of the CRC-24Q, built at compile time.
constexpr std::array<std::uint32_t, 256> MakeCrc24qTable() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t crc = i << 16;
    for (int k = 0; k < 8; ++k) {
      crc <<= 1;
      if (crc & 0x1000000u) crc ^= kCrc24qPolynomial;
    }
    table[i] = crc & 0xFFFFFFu;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrc24qTable = MakeCrc24qTable();

}  // namespace

std::uint32_t Crc24q(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0;
  for (const std::uint8_t b : bytes) {
    crc = ((crc << 8) & 0xFFFFFFu) ^ kCrc24qTable[((crc >> 16) ^ b) & 0xFFu];
  }
  return crc;
}

std::uint32_t Crc24qBits(std::span<const std::uint8_t> bytes, std::size_t first, std::size_t bits) {
  const BitReader reader(bytes);
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < bits; ++i) {
    const std::uint32_t in = reader.Bit(first + i);
    const std::uint32_t top = (crc >> 23) & 1u;
    crc = (crc << 1) & 0xFFFFFFu;
    if (top ^ in) crc ^= kCrc24qPolynomial & 0xFFFFFFu;
  }
  return crc;
}

std::array<std::uint8_t, 2> UbxChecksum(std::span<const std::uint8_t> bytes) {
  std::uint8_t a = 0, b = 0;
  for (const std::uint8_t x : bytes) {
    a = static_cast<std::uint8_t>(a + x);
    b = static_cast<std::uint8_t>(b + a);
  }
  return {a, b};
}

}  // namespace canyon::gnss::binary
