// The first demo, kept for quick checks (`canyon demo --open-sky`; docs/cli.md, "canyon
// demo"): the five positions of the TST experiment under an open sky on GPS, GLONASS, Galileo
// and BeiDou, simulated without a city, written as RINEX 3.04 and solved back from the files
// with wls-fde, exactly as `canyon solve` would.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "canyon/gnss/diagnostic.h"

namespace canyon::pipeline {

struct OpenSkyDemoOptions {
  std::string out_dir;  // created if needed: RX1.obs ... RX5.obs, demo.nav
  double duration_s = 600.0;
  double interval_s = 1.0;
  std::uint64_t seed = 1;
};

// One receiver's errors against its true position (m).
struct OpenSkyDemoReceiver {
  std::string id;
  std::size_t epochs = 0, solved = 0;
  double h_median_m = 0.0;  // upper median of the horizontal errors
  double h_mean_m = 0.0, v_mean_m = 0.0;
};

struct OpenSkyDemoResult {
  std::vector<OpenSkyDemoReceiver> receivers;
  std::string nav_path;  // out_dir/demo.nav
  // What could not be written (file, line 0) or read back; the run stops at the first.
  std::vector<gnss::Diagnostic> errors;
  bool write_failed = false;  // the errors are outputs that could not be written
};

OpenSkyDemoResult RunOpenSkyDemo(const OpenSkyDemoOptions& options);

}  // namespace canyon::pipeline
