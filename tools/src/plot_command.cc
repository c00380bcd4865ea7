// canyon plot errors: the horizontal error of RTKLIB .pos solution files against a truth, as a
// time-series PNG (one series per file), an optional east/north scatter PNG, and a table of
// statistics on stdout. Runs in canyon-city, which links OpenCV (docs/decisions/0003, 0005);
// docs/cli.md, "canyon plot errors".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "canyon/gnss/constants.h"
#include "canyon/gnss/frames.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/pipeline/solution_errors.h"
#include "canyon/plot/plot.h"
#include "commands.h"
#include "report.h"

namespace canyon::tools {
namespace {

using pipeline::EastNorthScatterChart;
using pipeline::EpochError;
using pipeline::ErrorsAgainstTruth;
using pipeline::ErrorStats;
using pipeline::HorizontalErrorTimeChart;
using pipeline::HorizontalStats;
using pipeline::ReadTruthCsv;
using pipeline::SolutionErrors;
using pipeline::Truth;
using pipeline::TruthOfReceiver;
using pipeline::TruthRows;

struct PlotErrorsArgs {
  std::vector<double> truth_ecef;  // X Y Z (m)
  std::vector<double> truth_llh;   // LAT LON (deg) H (m, ellipsoidal)
  std::string truth_csv;
  std::string receiver;
  std::vector<std::string> pos_paths;
  std::vector<std::string> labels;
  std::string out_path;
  std::string scatter_path;
  std::string title;
  std::optional<double> max_error_m;
  std::optional<double> scatter_radius_m;
  int width_px = 1200, height_px = 800;
  bool quiet = false;
};

constexpr const char* kCommand = "canyon plot errors";

int Usage(const std::string& message) {
  std::cerr << kCommand << ": " << message << '\n';
  return kExitUsage;
}

// The usage rules CLI11 does not check; "" or the message.
std::string CheckUsage(const PlotErrorsArgs& a) {
  const int truths = !a.truth_ecef.empty() + !a.truth_llh.empty() + !a.truth_csv.empty();
  if (truths != 1) {
    return "give the truth once: --truth-ecef X Y Z, --truth-llh LAT LON H or --truth-csv FILE";
  }
  if (!a.receiver.empty() && a.truth_csv.empty()) return "--receiver applies to --truth-csv";
  for (const double v : a.truth_ecef) {
    if (!std::isfinite(v)) return "--truth-ecef: expected three finite numbers (m)";
  }
  if (!a.truth_llh.empty()) {
    if (!(std::abs(a.truth_llh[0]) <= 90.0))
      return "--truth-llh: latitude must be in [-90, 90] deg";
    if (!(std::abs(a.truth_llh[1]) <= 360.0)) {
      return "--truth-llh: longitude must be in [-360, 360] deg";
    }
    if (!std::isfinite(a.truth_llh[2])) return "--truth-llh: height must be finite (m)";
  }
  if (!a.labels.empty() && a.labels.size() != a.pos_paths.size()) {
    return "--label: given " + std::to_string(a.labels.size()) + " times for " +
           std::to_string(a.pos_paths.size()) +
           " files; give one per file, in their order, or none";
  }
  if (a.max_error_m && !(*a.max_error_m > 0.0)) return "--max-error-m: must be > 0";
  if (a.scatter_radius_m && !(*a.scatter_radius_m > 0.0)) return "--scatter-radius-m: must be > 0";
  if (a.scatter_radius_m && a.scatter_path.empty())
    return "--scatter-radius-m applies to --scatter";
  plot::ChartOptions size;
  size.width_px = a.width_px;
  size.height_px = a.height_px;
  if (const std::string e = size.Validate(); !e.empty()) return "--width-px / --height-px: " + e;
  return "";
}

std::string Label(const PlotErrorsArgs& a, std::size_t i) {
  return a.labels.empty() ? std::filesystem::path(a.pos_paths[i]).stem().string() : a.labels[i];
}

// "1.234", or "-" for NaN (a file without epochs).
std::string Metres(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

void PrintTable(const std::vector<std::string>& labels,
                const std::vector<std::string>& paths,
                const std::vector<ErrorStats>& stats) {
  std::size_t w = 6;
  for (const std::string& l : labels) w = std::max(w, l.size());
  std::printf("%-*s %7s %10s %10s %10s %10s  %s\n",
              static_cast<int>(w),
              "series",
              "epochs",
              "mean_h_m",
              "median_h_m",
              "p95_h_m",
              "max_h_m",
              "file");
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const ErrorStats& s = stats[i];
    std::printf("%-*s %7zu %10s %10s %10s %10s  %s\n",
                static_cast<int>(w),
                labels[i].c_str(),
                s.epochs,
                Metres(s.mean_h_m).c_str(),
                Metres(s.median_h_m).c_str(),
                Metres(s.p95_h_m).c_str(),
                Metres(s.max_h_m).c_str(),
                paths[i].c_str());
  }
  std::fflush(stdout);
}

// The truth from the options, or the errors of the truth file; `usage` set when the truth file
// holds several receivers and none was chosen.
gnss::Parsed<Truth> LoadTruth(const PlotErrorsArgs& a, std::string& usage) {
  gnss::Parsed<Truth> truth;
  if (!a.truth_ecef.empty()) {
    truth.value = Truth::Static(Eigen::Vector3d(a.truth_ecef[0], a.truth_ecef[1], a.truth_ecef[2]));
    return truth;
  }
  if (!a.truth_llh.empty()) {
    truth.value = Truth::Static(gnss::EcefFromGeodetic(
        {a.truth_llh[0] * gnss::kDegToRad, a.truth_llh[1] * gnss::kDegToRad, a.truth_llh[2]}));
    return truth;
  }
  const gnss::Parsed<TruthRows> rows = ReadTruthCsv(a.truth_csv);
  if (!rows.ok()) {
    truth.errors = rows.errors;
    return truth;
  }
  if (a.receiver.empty() && rows.value.receivers.size() > 1) {
    std::string ids;
    for (const std::string& r : rows.value.receivers) ids += (ids.empty() ? "" : ", ") + r;
    usage =
        a.truth_csv + " holds the truth of receivers " + ids + ": choose one with --receiver ID";
    return truth;
  }
  return TruthOfReceiver(rows.value, a.truth_csv, a.receiver);
}

plot::Chart TimeSeriesChart(const PlotErrorsArgs& a,
                            const std::vector<std::string>& labels,
                            const std::vector<SolutionErrors>& errors) {
  plot::ChartOptions options;
  options.width_px = a.width_px;
  options.height_px = a.height_px;
  options.title = a.title.empty() ? "Horizontal error against the truth" : a.title;
  if (a.max_error_m) options.y.max = *a.max_error_m;
  std::vector<const std::vector<EpochError>*> series;
  for (const SolutionErrors& e : errors) series.push_back(&e.epochs);
  return HorizontalErrorTimeChart(std::move(options), labels, series);
}

plot::Chart ScatterChart(const PlotErrorsArgs& a,
                         const std::vector<std::string>& labels,
                         const std::vector<SolutionErrors>& errors) {
  plot::ChartOptions options;
  options.width_px = a.width_px;
  options.height_px = a.height_px;
  options.title = a.title.empty() ? "East and north of the truth" : a.title + ": east and north";
  // The truth in the middle: +-R around it, R the largest east or north offset and a margin
  // (at least 1 m), or the given radius.
  double radius_m = 1.0;
  std::vector<const std::vector<EpochError>*> series;
  for (const SolutionErrors& e : errors) {
    for (const EpochError& epoch : e.epochs) {
      radius_m = std::max(
          {radius_m, 1.05 * std::abs(epoch.error_enu.x()), 1.05 * std::abs(epoch.error_enu.y())});
    }
    series.push_back(&e.epochs);
  }
  if (a.scatter_radius_m) radius_m = *a.scatter_radius_m;
  return EastNorthScatterChart(std::move(options), radius_m, labels, series);
}

int WriteChart(const plot::Chart& chart, const std::string& path, bool quiet) {
  const plot::RenderedChart rendered = plot::Render(chart);
  if (const std::string e = plot::WritePng(rendered.image, path); !e.empty()) {
    std::cerr << "error: " << path << ": " << e << '\n';
    return kExitCantCreate;
  }
  if (!quiet) {
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(path, ec);
    std::fprintf(stderr,
                 "%s: wrote %s (%llu kB)\n",
                 kCommand,
                 path.c_str(),
                 static_cast<unsigned long long>(ec ? 0 : (bytes + 500) / 1000));
  }
  return kExitOk;
}

int RunPlotErrors(const PlotErrorsArgs& a) {
  if (const std::string usage = CheckUsage(a); !usage.empty()) return Usage(usage);
  std::vector<std::string> inputs = a.pos_paths;
  if (!a.truth_csv.empty()) inputs.insert(inputs.begin(), a.truth_csv);
  if (const int missing = CheckInputsExist(inputs); missing != kExitOk) return missing;

  // Every input read before any is judged, so that one run reports every located error.
  std::string usage;
  const gnss::Parsed<Truth> truth = LoadTruth(a, usage);
  std::vector<gnss::Parsed<gnss::PosFile>> files;
  std::size_t num_errors = truth.errors.size();
  for (const std::string& p : a.pos_paths) {
    files.push_back(gnss::ReadPosFile(p));
    num_errors += files.back().errors.size();
  }
  if (num_errors > 0) {
    PrintErrors(truth.errors);
    for (const auto& f : files) PrintErrors(f.errors);
    std::cerr << kCommand << ": " << num_errors << " input error(s); nothing plotted\n";
    return kExitDataError;
  }
  if (!usage.empty()) return Usage(usage);

  std::vector<std::string> labels;
  std::vector<SolutionErrors> errors;
  std::vector<ErrorStats> stats;
  for (std::size_t i = 0; i < files.size(); ++i) {
    labels.push_back(Label(a, i));
    errors.push_back(ErrorsAgainstTruth(files[i].value, truth.value));
    stats.push_back(HorizontalStats(errors.back().epochs));
    if (errors.back().without_truth > 0) {
      std::cerr << kCommand << ": warning: " << a.pos_paths[i] << ": "
                << errors.back().without_truth << " of " << files[i].value.records.size()
                << " epochs have no truth at their time and are left out\n";
    }
    if (errors.back().epochs.empty()) {
      std::cerr << kCommand << ": warning: " << a.pos_paths[i] << ": no epoch to plot\n";
    }
  }
  PrintTable(labels, a.pos_paths, stats);
  if (const int rc = WriteChart(TimeSeriesChart(a, labels, errors), a.out_path, a.quiet);
      rc != kExitOk) {
    return rc;
  }
  if (!a.scatter_path.empty()) {
    if (const int rc = WriteChart(ScatterChart(a, labels, errors), a.scatter_path, a.quiet);
        rc != kExitOk) {
      return rc;
    }
  }
  return kExitOk;
}

}  // namespace

void RegisterPlot(CLI::App& app, CommandRegistry& registry) {
  CLI::App* plot = app.add_subcommand("plot", "Figures (PNG) of solution files");
  plot->require_subcommand(1);
  auto args = std::make_shared<PlotErrorsArgs>();
  CLI::App* sub = plot->add_subcommand(
      "errors",
      "Horizontal error of RTKLIB .pos files against a truth: error over time (PNG), east/north "
      "scatter (PNG), and mean, median, p95 per file on stdout");
  sub->add_option("files", args->pos_paths, "RTKLIB .pos solution files (one series each)")
      ->required();
  auto* ecef = sub->add_option("--truth-ecef", args->truth_ecef, "true position X Y Z (ECEF, m)")
                   ->expected(3)
                   ->allow_extra_args(false);
  auto* llh =
      sub->add_option(
             "--truth-llh", args->truth_llh, "true position LAT LON H (deg, deg, m ellipsoidal)")
          ->expected(3)
          ->allow_extra_args(false);
  auto* csv = sub->add_option("--truth-csv",
                              args->truth_csv,
                              "truth per epoch: canyon simulate's truth.csv (gps_week, tow_s, "
                              "receiver, x/y/z_ecef_m or lat/lon/height)");
  ecef->excludes(llh)->excludes(csv);
  llh->excludes(csv);
  sub->add_option("--receiver", args->receiver, "the receiver of --truth-csv (its id)");
  sub->add_option("--label",
                  args->labels,
                  "legend name of each file, in their order (default: the file name without "
                  "its extension); repeat once per file")
      ->allow_extra_args(false);
  sub->add_option("--out", args->out_path, "PNG of the error over time")->required();
  sub->add_option("--scatter", args->scatter_path, "PNG of east/north of the truth");
  sub->add_option("--title", args->title, "title of the figures");
  sub->add_option(
      "--max-error-m", args->max_error_m, "top of the error axis (m; default: the data's)");
  sub->add_option("--scatter-radius-m",
                  args->scatter_radius_m,
                  "the scatter shows +-R m around the truth (default: every point)");
  sub->add_option("--width-px", args->width_px, "image width")->capture_default_str();
  sub->add_option("--height-px", args->height_px, "image height")->capture_default_str();
  sub->add_flag("-q,--quiet", args->quiet, "no summary of the files written on stderr");
  sub->final_callback([&registry, args] { registry.Set([args] { return RunPlotErrors(*args); }); });
}

}  // namespace canyon::tools
