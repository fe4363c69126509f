#pragma once
/// Scenario YAML (config/scenarios/*.yaml): what `hexapose simulate` runs.
///   kind: strut-test-bed   -> sim::StrutBedScenario (sim/strut_bed.hpp)
///   kind: hexapod          -> sim::HexapodScenario  (sim/hexapod.hpp)
/// Paths (`sensor`, `geometry`) are relative to the scenario file. Unknown keys, bad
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
  int runs = 1;               ///< default number of runs
  uint64_t seed = 1;          ///< default seed
  std::optional<sim::StrutBedScenario> strut_bed;
  std::optional<sim::HexapodScenario> hexapod;
};

/// Loads and validates a scenario (and the sensor and geometry files it names).
ScenarioConfig loadScenario(const std::string& path);

}  // namespace hexapose::io
