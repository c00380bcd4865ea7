// Explicit readers of binary data, internal to the gnss library: little-endian fields of byte
// streams (u-blox UBX) and big-endian bit fields (RTCM 3, the broadcast navigation messages),
// and the checksums those formats use. No type punning: bytes are assembled into integers with
// shifts and floats are reinterpreted with std::bit_cast (defined behaviour in C++20).
#pragma once

#include <array>
#include <bit>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <span>

namespace canyon::gnss::binary {

// Little-endian fields at byte offset `at` of `bytes` (the caller checks the length).
inline std::uint8_t U1(std::span<const std::uint8_t> bytes, std::size_t at) { return bytes[at]; }
inline std::uint16_t U2(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint16_t>(bytes[at] | (bytes[at + 1] << 8));
}
inline std::uint32_t U4(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint32_t>(bytes[at]) | (static_cast<std::uint32_t>(bytes[at + 1]) << 8) |
         (static_cast<std::uint32_t>(bytes[at + 2]) << 16) |
         (static_cast<std::uint32_t>(bytes[at + 3]) << 24);
}
inline std::uint64_t U8(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint64_t>(U4(bytes, at)) |
         (static_cast<std::uint64_t>(U4(bytes, at + 4)) << 32);
}
inline std::int8_t I1(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::int8_t>(bytes[at]);  // modular conversion (C++20)
}
inline std::int16_t I2(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::int16_t>(U2(bytes, at));
}
inline std::int32_t I4(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::int32_t>(U4(bytes, at));
}
// IEEE 754 single and double precision.
inline float R4(std::span<const std::uint8_t> bytes, std::size_t at) {
  return std::bit_cast<float>(U4(bytes, at));
}
inline double R8(std::span<const std::uint8_t> bytes, std::size_t at) {
  return std::bit_cast<double>(U8(bytes, at));
}

// Big-endian bit fields: bit 0 is the most significant bit of bytes[0] (RTCM 10403.3 section 3:
// "the most significant bit first"; the navigation messages are numbered the same way once
// packed MSB first). Reads past the end give zero bits; callers check lengths first.
class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}

  std::size_t size_bits() const { return bytes_.size() * 8; }

  // `length` bits (0..64) from bit `first` as an unsigned number.
  std::uint64_t Unsigned(std::size_t first, int length) const {
    assert(length >= 0 && length <= 64);
    std::uint64_t value = 0;
    for (int i = 0; i < length; ++i) value = (value << 1) | Bit(first + static_cast<std::size_t>(i));
    return value;
  }
  // Two's complement.
  std::int64_t Signed(std::size_t first, int length) const {
    if (length == 0) return 0;
    const std::uint64_t u = Unsigned(first, length);
    if (length == 64) return static_cast<std::int64_t>(u);
    const std::uint64_t sign = std::uint64_t{1} << (length - 1);
    return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
  }
  // Sign bit then magnitude (GLONASS ICD 5.1 section 4.4, RTCM DF "int(n) sign-magnitude").
  std::int64_t SignMagnitude(std::size_t first, int length) const {
    if (length == 0) return 0;
    const auto magnitude = static_cast<std::int64_t>(Unsigned(first + 1, length - 1));
    return Bit(first) ? -magnitude : magnitude;
  }
  unsigned Bit(std::size_t index) const {
    const std::size_t byte = index / 8;
    if (byte >= bytes_.size()) return 0;
    return (bytes_[byte] >> (7 - index % 8)) & 1u;
  }

 private:
  std::span<const std::uint8_t> bytes_;
};

// Sequential big-endian reads (RTCM messages are read field after field).
class BitCursor {
 public:
  explicit BitCursor(std::span<const std::uint8_t> bytes) : reader_(bytes) {}
  std::uint64_t U(int length) {
    const std::uint64_t v = reader_.Unsigned(pos_, length);
    pos_ += static_cast<std::size_t>(length);
    return v;
  }
  std::int64_t S(int length) {
    const std::int64_t v = reader_.Signed(pos_, length);
    pos_ += static_cast<std::size_t>(length);
    return v;
  }
  std::int64_t SM(int length) {
    const std::int64_t v = reader_.SignMagnitude(pos_, length);
    pos_ += static_cast<std::size_t>(length);
    return v;
  }
  void Skip(int length) { pos_ += static_cast<std::size_t>(length); }
  std::size_t position() const { return pos_; }
  // True when `length` more bits are inside the data.
  bool Has(std::size_t length) const { return pos_ + length <= reader_.size_bits(); }
  bool overrun() const { return pos_ > reader_.size_bits(); }

 private:
  BitReader reader_;
  std::size_t pos_ = 0;
};

// Packs bits into bytes MSB first (for the navigation-message buffers).
template <std::size_t kBytes>
class BitWriter {
 public:
  void Put(std::uint64_t value, int length) {
    for (int i = length - 1; i >= 0; --i) {
      if ((value >> i) & 1u) bytes_[pos_ / 8] |= static_cast<std::uint8_t>(0x80u >> (pos_ % 8));
      ++pos_;
    }
  }
  std::size_t position() const { return pos_; }
  const std::array<std::uint8_t, kBytes>& bytes() const { return bytes_; }

 private:
  std::array<std::uint8_t, kBytes> bytes_{};
  std::size_t pos_ = 0;
};

// CRC-24Q (Qualcomm), generator 0x1864CFB, initial value 0, no reflection: RTCM 10403.3
// section 4.2 and Galileo OS SIS ICD 2.0 section 4.3.2.1 (I/NAV pages).
std::uint32_t Crc24q(std::span<const std::uint8_t> bytes);
// The same over `bits` bits starting at bit `first` (MSB first) of `bytes`.
std::uint32_t Crc24qBits(std::span<const std::uint8_t> bytes, std::size_t first, std::size_t bits);

// The 8-bit Fletcher checksum of UBX frames over class, id, length and payload (u-blox ZED-F9P
// Interface Description 5.4 "UBX checksum").
std::array<std::uint8_t, 2> UbxChecksum(std::span<const std::uint8_t> bytes);

}  // namespace canyon::gnss::binary
