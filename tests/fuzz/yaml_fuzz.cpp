// libFuzzer target: the YAML readers, one per build (HEXAPOSE_FUZZ_YAML):
//   0 geometry (loadGeometry)   1 sensor (loadSensor)   2 scenario (loadScenario, with the
//   shipped sensor and geometry files reachable as ../sensors, ../hexapods)   3 bias (loadBiasYaml)
//   4 machine (loadMachine)
#include <filesystem>

#include "fuzz_common.hpp"
#include "hexapose/io/bias_yaml.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#if HEXAPOSE_FUZZ_YAML == 4
#include "hexapose/io/machine_yaml.hpp"
#endif

#ifndef HEXAPOSE_FUZZ_YAML
#error "define HEXAPOSE_FUZZ_YAML"
#endif

namespace {
using namespace hexapose;

// scratch/scenarios/input.yaml sees ../hexapods and ../sensors as in config/.
[[maybe_unused]] std::string scenarioFile() {  // used by the scenario target only
  static const bool linked = [] {
    const auto& dir = fuzz::scratchDir();
    std::filesystem::create_directories(dir / "scenarios");
    for (const char* sub : {"hexapods", "sensors", "examples"}) {
      std::filesystem::create_directory_symlink(std::filesystem::path(HEXAPOSE_SOURCE_DIR) / "config" / sub, dir / sub);
    }
    return true;
  }();
  (void)linked;
  return "scenarios/input.yaml";
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
#if HEXAPOSE_FUZZ_YAML == 2
  const std::string path = fuzz::writeInput(data, size, scenarioFile());
#else
  const std::string path = fuzz::writeInput(data, size, "input.yaml");
#endif
  fuzz::expectOnlyInputErrors(
      path,
      [&] {
#if HEXAPOSE_FUZZ_YAML == 0
        (void)io::loadGeometry(path);
#elif HEXAPOSE_FUZZ_YAML == 1
        (void)io::loadSensor(path);
#elif HEXAPOSE_FUZZ_YAML == 2
        (void)io::loadScenario(path);
#elif HEXAPOSE_FUZZ_YAML == 3
        (void)io::loadBiasYaml(path);
#elif HEXAPOSE_FUZZ_YAML == 4
        (void)io::loadMachine(path);
#endif
      },
      /*name_must_match=*/HEXAPOSE_FUZZ_YAML != 2);
  return 0;
}
