// Positioning errors of solutions against a truth, for `canyon run` and `canyon plot errors`:
// the truth as one point or as canyon simulate's truth.csv, the east/north/up error of every
// epoch in the truth's horizon, the statistics of the horizontal error, and the charts of them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/solution_io.h"
#include "canyon/gnss/time.h"
#include "canyon/plot/plot.h"

namespace canyon::pipeline {

// The true position: one point for every epoch, or one per epoch time.
class Truth {
 public:
  static Truth Static(const Eigen::Vector3d& pos_ecef);
  // Positions keyed by their time rounded to the millisecond (the .pos files' resolution).
  static Truth PerEpoch(std::map<std::int64_t, Eigen::Vector3d> pos_ecef_by_ms);

  // The truth at a solution's time; nullopt when a per-epoch truth has none within 0.5 ms.
  std::optional<Eigen::Vector3d> At(const gnss::GpsTime& time) const;
  bool is_static() const { return static_pos_ecef_.has_value(); }
  std::size_t size() const { return is_static() ? 1 : by_ms_.size(); }

 private:
  std::optional<Eigen::Vector3d> static_pos_ecef_;
  std::map<std::int64_t, Eigen::Vector3d> by_ms_;
};

std::int64_t MillisecondKey(const gnss::GpsTime& time);

// canyon simulate's truth.csv (docs/simulator.md): the columns gps_week, tow_s and either
// x_ecef_m, y_ecef_m, z_ecef_m or lat_deg, lon_deg, height_m, found by the header's names;
// `receiver` when the file has it. Every bad row is reported as `file:line: column: message`.
struct TruthRows {
  struct Row {
    std::string receiver;  // "" when the file has no receiver column
    gnss::GpsTime time;
    Eigen::Vector3d pos_ecef = Eigen::Vector3d::Zero();
    int line = 0;
  };
  bool has_receiver_column = false;
  std::vector<Row> rows;
  std::vector<std::string> receivers;  // distinct ids in the order of their first row
};
gnss::Parsed<TruthRows> ReadTruthCsv(const std::string& path);

// The truth of one receiver (`receiver` "" takes every row: the file must hold one receiver,
// checked by the caller). A second row of the receiver at the same millisecond is an error.
gnss::Parsed<Truth> TruthOfReceiver(const TruthRows& rows,
                                    const std::string& path,
                                    const std::string& receiver);

struct EpochError {
  gnss::GpsTime time;
  Eigen::Vector3d error_enu = Eigen::Vector3d::Zero();  // solution - truth, truth's horizon (m)
  double error_h_m = 0.0;                               // |(east, north)|
};

struct SolutionErrors {
  std::vector<EpochError> epochs;  // in file order
  std::size_t without_truth = 0;   // rows with no truth at their time (left out)
};
SolutionErrors ErrorsAgainstTruth(const gnss::PosFile& pos, const Truth& truth);

// The horizontal error (m) of a position against the truth at `time`, in the truth's horizon;
// nullopt without either.
std::optional<double> HorizontalErrorAt(const std::optional<Eigen::Vector3d>& pos_ecef,
                                        const Truth& truth,
                                        const gnss::GpsTime& time);

// Horizontal error statistics: mean, median (mean of the middle two for an even count),
// nearest-rank 95th percentile (the ceil(0.95 n)-th smallest) and maximum; NaN without epochs.
struct ErrorStats {
  std::size_t epochs = 0;
  double mean_h_m = 0.0, median_h_m = 0.0, p95_h_m = 0.0, max_h_m = 0.0;
};
ErrorStats HorizontalStats(const std::vector<EpochError>& epochs);

// The solutions east and north of the truth: `options` (title, size) with the axes titled, an
// equal aspect and +-radius_m around the truth; one series of points (error_enu) per label and
// vector of `series`, then the truth as a yellow star at (0, 0).
plot::Chart EastNorthScatterChart(plot::ChartOptions options,
                                  double radius_m,
                                  const std::vector<std::string>& labels,
                                  const std::vector<const std::vector<EpochError>*>& series);

// The horizontal error over time: `options` (title, size, y.max) with the axes titled, the y
// axis from 0, time from the first epoch of any series (minutes beyond two hours), one line per
// label and vector of `series`.
plot::Chart HorizontalErrorTimeChart(plot::ChartOptions options,
                                     const std::vector<std::string>& labels,
                                     const std::vector<const std::vector<EpochError>*>& series);

}  // namespace canyon::pipeline
