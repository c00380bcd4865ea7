// libFuzzer targets of the receiver-log decoders (docs/formats.md): arbitrary bytes through the
// UBX, RTCM 3 and GnssLogger decoders and the format detection. Every input must decode without
// a crash, a sanitizer report or an escaping exception, and every warning must be located (a
// byte offset inside the input for the binary formats, a line for text). Built by
// scripts/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined); CANYON_FUZZ_DECODER picks the
// decoder at compile time: 1 UBX, 2 RTCM 3, 3 Android GnssLogger, 0 detection then decoding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "canyon/gnss/android_log.h"
#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/rtcm3.h"
#include "canyon/gnss/time.h"
#include "canyon/gnss/ubx.h"

#ifndef CANYON_FUZZ_DECODER
#define CANYON_FUZZ_DECODER 0
#endif

namespace {

using canyon::gnss::Parsed;
using canyon::gnss::ReceiverLog;

void Check(const Parsed<ReceiverLog>& r, std::size_t size, bool text) {
  for (const auto& d : r.warnings) {
    // The "N more of this kind" summaries have no place of their own.
    if (d.message.find("more of this kind") != std::string::npos) continue;
    const bool located = text ? d.line > 0 : (d.byte >= 0 && static_cast<std::size_t>(d.byte) < size);
    if (!located) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  canyon::gnss::ReceiverReadOptions options;
  // A fixed day: RTCM streams without their own dating are decoded too.
  options.date = canyon::gnss::GpsTime::FromWeekTow(2300, 0.0);
  options.max_diagnostics_per_kind = 5;
#if CANYON_FUZZ_DECODER == 1
  Check(canyon::gnss::DecodeUbx(bytes, "fuzz", options), size, false);
#elif CANYON_FUZZ_DECODER == 2
  Check(canyon::gnss::DecodeRtcm3(bytes, "fuzz", options), size, false);
#elif CANYON_FUZZ_DECODER == 3
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Check(canyon::gnss::DecodeAndroidGnssLog(text, "fuzz", options), size, true);
#else
  const auto format = canyon::gnss::DetectReceiverFormat(bytes);
  if (format != canyon::gnss::ReceiverFormat::kRinex) {
    const auto r = canyon::gnss::ReadReceiverLog(bytes, "fuzz", options);
    Check(r, size, format == canyon::gnss::ReceiverFormat::kAndroid);
  }
#endif
  return 0;
}
