// The linearised measurement models the SPP and double-difference solvers iterate on, at a
// state the caller gives: the design matrix each Gauss-Newton step uses and the residuals of
// the same model, so that a test holds the analytic rows against central differences of the
// residuals (GTSAM's habit, tests/gnss/linearisation_test.cc) and a diagnostic can look at the
// geometry. Nothing is estimated.
//
// Frames and units: positions in WGS-84 ECEF metres, clocks c*dt in metres; design-matrix
// entries are metres of modelled measurement per metre of state.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "canyon/gnss/double_difference.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/gnss/measurement.h"
#include "canyon/gnss/sat_id.h"
#include "canyon/gnss/spp.h"
#include "canyon/gnss/time.h"

namespace canyon::gnss {

struct SppLinearisation {
  // Row k models measurements[measurement[k]]: those SppSolver::ModelAt reports kUsed at the
  // state, in measurement order.
  std::vector<std::size_t> measurement;
  // The state: rx_pos_ecef (columns 0-2), then one receiver clock per clock group with rows;
  // clock_column[Index(c)] is the column of group c, -1 when it has none (QZSS shares GPS's
  // with SppOptions::qzss_shares_gps_clock).
  std::array<int, kNumConstellations> clock_column{};
  Eigen::MatrixXd h;           // d(modelled pseudorange)/d(state), rows x (3 + clocks)
  Eigen::VectorXd residual_m;  // measured - modelled (ModelAt's residual_m)
};

// The linearisation of solver.Solve's pseudorange model at (rx_pos_ecef, rx_clock_bias_m),
// with the solver's masks, corrections and weights evaluated there as its final pass does.
SppLinearisation LineariseSpp(const SppSolver& solver,
                              const GpsTime& rx_time,
                              std::span<const CodeMeasurement> measurements,
                              const NavData& nav,
                              const Eigen::Vector3d& rx_pos_ecef,
                              const std::array<double, kNumConstellations>& rx_clock_bias_m);

struct DdLinearisation {
  std::string error;  // not empty: the input is invalid (DdSolution::error's text); rest empty
  // (satellite, reference) of each row, in the solver's order (DdSolution::dds).
  std::vector<std::pair<SatId, SatId>> dds;
  Eigen::MatrixXd h;           // d(modelled DD)/d(rover position ECEF), n_DD x 3
  Eigen::VectorXd residual_m;  // observed - modelled double differences
};

// The linearisation of solver.Solve's double-difference model with the rover at
// rover_pos_ecef: the satellites, references and weights those of Solve's first pass (chosen
// at the rover's a-priori rover.rx_pos_ecef), no consistency check. Empty rows when the rover
// position is not near the Earth's surface.
DdLinearisation LineariseDoubleDifferences(const DoubleDifferenceSolver& solver,
                                           const DdReceiverEpoch& rover,
                                           const DdReceiverEpoch& base,
                                           const NavData& nav,
                                           const Eigen::Vector3d& rover_pos_ecef);

}  // namespace canyon::gnss
