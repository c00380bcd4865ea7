// Running a scenario: the city (a model file at its origin, a generated city around the origin,
// or none for open sky), its ray-tracing scene, facets and edges, the ephemerides (synthesized
// for the span, or read from RINEX), the receivers with their models, then the measurement
// generator (sim/generator.h) and the output files (sim/outputs.h). docs/simulator.md,
// "Running scenarios".
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "canyon/citymodels/city_mesh.h"
#include "canyon/gnss/diagnostic.h"
#include "canyon/gnss/ephemeris.h"
#include "canyon/raytrace/edges.h"
#include "canyon/raytrace/facets.h"
#include "canyon/raytrace/scene.h"
#include "canyon/scenarios/scenario.h"
#include "canyon/sim/generator.h"
#include "canyon/sim/outputs.h"

namespace canyon::scenarios {

struct RunOptions {
  int threads = 0;  // 0: the hardware's; the output does not depend on it
  // Simulate only the first duration_s seconds of the scenario (tests keep runs short while
  // the files keep their full spans); nullopt: the scenario's own span.
  std::optional<double> duration_s;
  // Called with (receiver-epochs done, total) as the simulation advances.
  sim::SimulationProgress progress;
};

// Everything a scenario needs before the simulation starts. Move-only (it owns the scene).
struct PreparedScenario {
  Scenario scenario;
  std::optional<citymodels::CityMesh> mesh;  // absent for open sky
  std::unique_ptr<raytrace::Scene> scene;
  std::optional<raytrace::FacetSet> facets;  // when reflections are on
  std::optional<raytrace::EdgeSet> edges;    // when diffraction is on
  gnss::NavData nav;
  std::vector<sim::ReceiverSetup> receivers;
  sim::SimulationOptions options;
  // Facts worth telling the user that do not stop the run (e.g. a receiver inside a building).
  std::vector<std::string> warnings;

  sim::CityPropagation city() const;
};

// Builds the city, scene, navigation data, receivers and simulation options of a valid
// scenario (as LoadScenarioFile returns it). Problems of the files it reads (a city model that
// does not load, a navigation file with errors, no ephemeris for the span) come back located.
gnss::Parsed<PreparedScenario> PrepareScenario(const Scenario& scenario,
                                               const RunOptions& options = {});

// The receiver model of a receiver spec: the named built-in model with the spec's overrides
// (cn0_offset_dbhz added to every constellation's offset; tracking_threshold_dbhz replacing
// the threshold, the acquisition threshold kept the same distance above it unless
// acquisition_threshold_dbhz is given too; ray_combination replacing the correlators' rule).
sim::ReceiverModel ReceiverModelOf(const ReceiverSpec& spec);


struct RunResult {
  sim::SimulationResult simulation;
  sim::OutputFiles files;
  std::vector<std::string> warnings;
  // out_dir/city.obj when the scenario's city is generated (OBJ with its origin in the
  // header, as `canyon model generate` writes it); "" otherwise.
  std::string city_model_path;
  double prepare_s = 0.0;   // wall-clock seconds to build the city, scene and ephemerides
  double simulate_s = 0.0;  // ... to simulate
  double write_s = 0.0;     // ... to write the files
};

// Prepares, simulates and writes every output into out_dir. Errors as PrepareScenario's, plus
// one for outputs that cannot be written (file out_dir, line 0).
gnss::Parsed<RunResult> RunScenario(const Scenario& scenario,
                                    const std::string& out_dir,
                                    const RunOptions& options = {});

}  // namespace canyon::scenarios
