// Building receiver-log frames in tests, independently of the decoders: UBX frames with their
// Fletcher checksum, RTCM 3 frames with their CRC-24Q (computed bit by bit here), MSB-first bit
// packing for RTCM payloads and little-endian byte writing for UBX payloads.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace canyon::testing {

using Bytes = std::vector<std::uint8_t>;

// Little-endian fields appended to a UBX payload.
class LeWriter {
 public:
  LeWriter& U1(std::uint32_t v) { return Put(v, 1); }
  LeWriter& U2(std::uint32_t v) { return Put(v, 2); }
  LeWriter& U4(std::uint32_t v) { return Put(v, 4); }
  LeWriter& I4(std::int32_t v) { return Put(static_cast<std::uint32_t>(v), 4); }
  LeWriter& R4(float v) { return Put(std::bit_cast<std::uint32_t>(v), 4); }
  LeWriter& R8(double v) {
    const auto u = std::bit_cast<std::uint64_t>(v);
    Put(static_cast<std::uint32_t>(u), 4);
    return Put(static_cast<std::uint32_t>(u >> 32), 4);
  }
  LeWriter& Zeros(std::size_t n) {
    bytes_.insert(bytes_.end(), n, 0);
    return *this;
  }
  const Bytes& bytes() const { return bytes_; }

 private:
  LeWriter& Put(std::uint32_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  Bytes bytes_;
};

inline Bytes UbxFrame(std::uint8_t msg_class, std::uint8_t msg_id, const Bytes& payload) {
  // Sized first, then filled (GCC 12 warns of a bounds overrun, falsely, when a short
  // initializer list is grown by insert).
  Bytes f(6 + payload.size());
  f[0] = 0xB5;
  f[1] = 0x62;
  f[2] = msg_class;
  f[3] = msg_id;
  f[4] = static_cast<std::uint8_t>(payload.size() & 0xFF);
  f[5] = static_cast<std::uint8_t>(payload.size() >> 8);
  std::copy(payload.begin(), payload.end(), f.begin() + 6);
  std::uint8_t a = 0, b = 0;
  for (std::size_t i = 2; i < f.size(); ++i) {
    a = static_cast<std::uint8_t>(a + f[i]);
    b = static_cast<std::uint8_t>(b + a);
  }
  f.push_back(a);
  f.push_back(b);
  return f;
}

// MSB-first bit packing.
class BitPacker {
 public:
  BitPacker& U(std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) PutBit((v >> i) & 1u);
    return *this;
  }
  BitPacker& S(std::int64_t v, int n) { return U(static_cast<std::uint64_t>(v), n); }
  BitPacker& SM(std::int64_t v, int n) {  // sign-magnitude
    return U(v < 0 ? 1 : 0, 1).U(static_cast<std::uint64_t>(v < 0 ? -v : v), n - 1);
  }
  std::size_t bits() const { return bits_; }
  Bytes bytes() const { return bytes_; }

 private:
  void PutBit(unsigned b) {
    if (bits_ % 8 == 0) bytes_.push_back(0);
    if (b) bytes_.back() |= static_cast<std::uint8_t>(0x80u >> (bits_ % 8));
    ++bits_;
  }
  Bytes bytes_;
  std::size_t bits_ = 0;
};

// CRC-24Q bit by bit (RTCM 10403.3 4.2: generator 0x1864CFB, initial 0): the test's own.
inline std::uint32_t TestCrc24q(const Bytes& data) {
  std::uint32_t crc = 0;
  for (const std::uint8_t byte : data) {
    for (int i = 7; i >= 0; --i) {
      const std::uint32_t bit = (byte >> i) & 1u;
      const std::uint32_t top = (crc >> 23) & 1u;
      crc = (crc << 1) & 0xFFFFFFu;
      if (top ^ bit) crc ^= 0x864CFBu;
    }
  }
  return crc;
}

inline Bytes Rtcm3Frame(const Bytes& message) {
  Bytes f(3 + message.size());
  f[0] = 0xD3;
  f[1] = static_cast<std::uint8_t>((message.size() >> 8) & 0x03);
  f[2] = static_cast<std::uint8_t>(message.size() & 0xFF);
  std::copy(message.begin(), message.end(), f.begin() + 3);
  const std::uint32_t crc = TestCrc24q(f);
  f.push_back(static_cast<std::uint8_t>(crc >> 16));
  f.push_back(static_cast<std::uint8_t>(crc >> 8));
  f.push_back(static_cast<std::uint8_t>(crc));
  return f;
}

inline Bytes Concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

inline Bytes BytesOf(const std::string& text) { return Bytes(text.begin(), text.end()); }

// The header lines of a GnssLogger log written in tests: the version line, the columns of the
// Raw rows (those the decoder reads, in GnssLogger's order) and of the Fix rows.
inline constexpr const char* kGnssLoggerHeader =
    "# Version: v3.0.6.0 Platform: 13 Manufacturer: Google Model: Pixel 7 Pro\n"
    "# Raw,utcTimeMillis,TimeNanos,LeapSecond,FullBiasNanos,BiasNanos,"
    "HardwareClockDiscontinuityCount,Svid,TimeOffsetNanos,State,ReceivedSvTimeNanos,"
    "ReceivedSvTimeUncertaintyNanos,Cn0DbHz,PseudorangeRateMetersPerSecond,"
    "PseudorangeRateUncertaintyMetersPerSecond,AccumulatedDeltaRangeState,"
    "AccumulatedDeltaRangeMeters,AccumulatedDeltaRangeUncertaintyMeters,CarrierFrequencyHz,"
    "ConstellationType,CodeType\n"
    "# Fix,Provider,LatitudeDegrees,LongitudeDegrees,AltitudeMeters,SpeedMps,AccuracyMeters,"
    "BearingDegrees,UnixTimeMillis,VerticalAccuracyMeters\n";

}  // namespace canyon::testing
