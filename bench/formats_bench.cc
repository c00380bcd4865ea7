// The receiver-log decoders (docs/formats.md): MB/s of each in memory (the file read once, the
// decode timed: DecodeUbx, DecodeRtcm3, DecodeAndroidGnssLog), and whole-process conversion to
// RINEX 3.04 beside RTKLIB's convbin on the same file in the same run (`canyon convert FILE --to
// rinex --out DIR --nav-out` and `convbin -r FMT -v 3.04 -od -os -o OBS -n NAV FILE`: start-up,
// decoding and writing), with the peak resident memory of each child (child_run.h).
// convbin reads no GnssLogger text: the Android log has canyon's figures only.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "canyon/gnss/android_log.h"
#include "canyon/gnss/receiver_log.h"
#include "canyon/gnss/rtcm3.h"
#include "canyon/gnss/time.h"
#include "canyon/gnss/ubx.h"
#include "child_run.h"
#include "shared_datasets.h"

namespace {

using canyon::gnss::ReceiverFormat;

std::string Shared(const std::string& rel) {
  return std::string(CANYON_SHARED_DATA_DIR) + "/" + rel;
}

std::vector<std::uint8_t> Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                   std::istreambuf_iterator<char>());
}

// The largest log of each format in receiver-formats/ (NOTES.md).
struct Case {
  std::string rel;
  ReceiverFormat format;
  std::string convbin_format;  // "" when convbin cannot read it
  std::string convbin_tr;      // convbin -tr for RTCM
  std::string date;            // canyon --date for RTCM
};
const Case kUbx = {"receiver-formats/ubx/pygnssutils/pygpsdata_testobsdata.log",
                   ReceiverFormat::kUbx,
                   "ubx",
                   "",
                   ""};
const Case kRtcm = {"receiver-formats/rtcm/gnss-converters/week-rollover-STR24.rtcm3",
                    ReceiverFormat::kRtcm3,
                    "rtcm3",
                    "2018/07/14 23:50:00",
                    "2018-07-14"};
const Case kAndroid = {"receiver-formats/android/2023-09-07-18-59-us-ca_pixel7pro/gnss_log.txt",
                       ReceiverFormat::kAndroid,
                       "",
                       "",
                       ""};

void BM_Decode(benchmark::State& state, const Case& c) {
  const std::string path = Shared(c.rel);
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("real data missing");
    return;
  }
  const std::vector<std::uint8_t> bytes = Slurp(path);
  canyon::gnss::ReceiverReadOptions options;
  if (!c.date.empty()) options.date = canyon::gnss::ParseCivilTime(c.date + " 00:00:00");
  std::size_t epochs = 0;
  for (auto _ : state) {
    canyon::gnss::Parsed<canyon::gnss::ReceiverLog> r;
    switch (c.format) {
      case ReceiverFormat::kUbx:
        r = canyon::gnss::DecodeUbx(bytes, "bench", options);
        break;
      case ReceiverFormat::kRtcm3:
        r = canyon::gnss::DecodeRtcm3(bytes, "bench", options);
        break;
      default:
        r = canyon::gnss::DecodeAndroidGnssLog(
            std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
            "bench",
            options);
        break;
    }
    epochs = r.value.obs.epochs.size();
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
  state.counters["file_MB"] = static_cast<double>(bytes.size()) * 1e-6;
  state.counters["epochs"] = static_cast<double>(epochs);
}

void BM_ConvertVsConvbin(benchmark::State& state, const Case& c) {
  const std::string path = Shared(c.rel);
  const bool peer = !c.convbin_format.empty() && std::filesystem::exists("/usr/bin/convbin");
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("real data missing");
    return;
  }
  const double mb = static_cast<double>(std::filesystem::file_size(path)) * 1e-6;
  const auto dir = std::filesystem::temp_directory_path() / "canyon-formats-bench";
  std::filesystem::create_directories(dir);
  std::vector<std::string> canyon = {CANYON_BINARY,
                                     "convert",
                                     path,
                                     "--to",
                                     "rinex",
                                     "--out",
                                     dir.string(),
                                     "--nav-out",
                                     "-q",
                                     "--name",
                                     "canyon"};
  if (!c.date.empty()) {
    canyon.push_back("--date");
    canyon.push_back(c.date);
  }
  std::vector<std::string> convbin = {"/usr/bin/convbin",
                                      "-r",
                                      c.convbin_format,
                                      "-v",
                                      "3.04",
                                      "-od",
                                      "-os",
                                      "-o",
                                      (dir / "convbin.obs").string(),
                                      "-n",
                                      (dir / "convbin.nav").string()};
  if (!c.convbin_tr.empty()) {
    convbin.push_back("-tr");
    const std::size_t space = c.convbin_tr.find(' ');
    convbin.push_back(c.convbin_tr.substr(0, space));
    convbin.push_back(c.convbin_tr.substr(space + 1));
  }
  convbin.push_back(path);
  double canyon_s = 0.0, convbin_s = 0.0;
  long canyon_kb = 0, convbin_kb = 0;
  for (auto _ : state) {
    const canyon::bench::RunStats a = canyon::bench::Run(canyon);
    if (a.status != 0) {
      state.SkipWithError("canyon convert failed");
      return;
    }
    canyon_s += a.wall_s;
    canyon_kb = std::max(canyon_kb, a.max_rss_kb);
    if (peer) {
      const canyon::bench::RunStats b = canyon::bench::Run(convbin);
      if (b.status != 0) {
        state.SkipWithError("convbin failed");
        return;
      }
      convbin_s += b.wall_s;
      convbin_kb = std::max(convbin_kb, b.max_rss_kb);
    }
    state.SetIterationTime(a.wall_s);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["file_MB"] = mb;
  state.counters["canyon_ms"] = 1e3 * canyon_s / n;
  state.counters["canyon_MBps"] = mb * n / canyon_s;
  state.counters["canyon_peak_MiB"] = static_cast<double>(canyon_kb) / 1024.0;
  if (peer) {
    state.counters["convbin_ms"] = 1e3 * convbin_s / n;
    state.counters["convbin_MBps"] = mb * n / convbin_s;
    state.counters["convbin_peak_MiB"] = static_cast<double>(convbin_kb) / 1024.0;
    state.counters["time_ratio"] = canyon_s / convbin_s;
  }
}

BENCHMARK_CAPTURE(BM_Decode, ubx, kUbx)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Decode, rtcm3, kRtcm)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Decode, android, kAndroid)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ConvertVsConvbin, ubx, kUbx)
    ->UseManualTime()
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ConvertVsConvbin, rtcm3, kRtcm)
    ->UseManualTime()
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ConvertVsConvbin, android, kAndroid)
    ->UseManualTime()
    ->Iterations(5)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
