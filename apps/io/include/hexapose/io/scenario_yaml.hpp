#pragma once
/// Scenario YAML (config/scenarios/*.yaml): what `hexapose simulate` runs.
///   kind: strut-test-bed   -> sim::StrutBedScenario (sim/strut_bed.hpp)
///   kind: hexapod          -> sim::HexapodScenario  (sim/hexapod.hpp)
/// A hexapod scenario names its machine either through `plant:` (the shared plant file,
/// config/machines/*.yaml, kind: hexapod-machine, with the geometry, the `nominal:` machine
/// and its `as_built:` truth) or, as before, through `geometry:`, `platform:` and `encoder:`
/// (then the truth is the nominal machine); not both.
/// Paths (`sensor`, `geometry`, `plant`) are relative to the file naming them. Unknown keys, bad
/// values, a sample rate below twice the sensor's band limit and a move outside the
/// stroke are errors naming the file and key.
#include <cstdint>
#include <optional>
#include <string>

#include "hexapose/io/yaml.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "hexapose/sim/strut_bed.hpp"

namespace hexapose::io {

struct ScenarioConfig {
  std::string path;  ///< the scenario file
  std::string name;
  std::string sensor_path;    ///< resolved
  std::string geometry_path;  ///< resolved (hexapod only)
  std::string plant_path;     ///< resolved shared plant file (hexapod with `plant:` only)
  int runs = 1;               ///< default number of runs
  uint64_t seed = 1;          ///< default seed
  std::optional<sim::StrutBedScenario> strut_bed;
  std::optional<sim::HexapodScenario> hexapod;
};

/// Loads and validates a scenario (and the sensor and geometry files it names).
ScenarioConfig loadScenario(const std::string& path);

/// Replaces the IMU of config's hexapod scenario by the six-axis sensor file `sensor_path`
/// (--sensor of estimate and commission: the simulated IMU, and what the estimator or the
/// commissioning prior knows of it) and names it in config.sensor_path. Throws InputError
/// naming the sensor file when it is no six-axis IMU or does not suit the scenario (its band
/// limit above half the sample rate). Precondition: config.hexapod.
void replaceSensor(ScenarioConfig* config, const std::string& sensor_path);

}  // namespace hexapose::io
