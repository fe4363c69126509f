// Monte-Carlo consistency of the per-strut estimator (issue 8), experiments/consistency.hpp:
// over N seeds of a scenario, the average NEES of the 6-D platform pose error against the
// filter's own covariance and the average NIS of each strut's scalar update, each with its
// two-sided 95 % chi-square band for the mean of N runs, split into the rest-hold cycles and
// the others.
//
//   consistency_benchmark [--scenario FILE] [--sensor FILE] [--seeds N] [--first-seed S]
//                         [--plant priors|drawing|as-built] [--as-built] [--zero-prior LIST] [--keep-imu]
//                         [--centred-play] [--profile]
//
// --plant priors (the default): each seed's plant drawn from the priors the filter states, the
// honest check. drawing: the plant built to the drawing (the check before; uncertainty the
// filter carries is never realised). as-built (or --as-built): the plant file's one machine.
// --zero-prior takes comma-separated names (compliance, inertia, cg, damping, backlash, mount,
// lever, time) whose sigma is set to zero in the filter's machine model and hence in the draw:
// each cause measured apart; --keep-imu keeps the sensor file's constant IMU errors (no draw), --centred-play starts
// every drive's play centred. --profile prints the mean NEES per 0.1 s. Prints the figures; asserts nothing (a tool;
// tests/fusion/consistency_test.cpp asserts).
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "hexapose/experiments/consistency.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"

using namespace hexapose;

namespace {

bool zeroPrior(const std::string& name, fusion::MachineModel* m) {
  fusion::MachineModelSigma& s = m->sigma;
  if (name == "compliance") {
    s.mass_over_stiffness.setZero();
  } else if (name == "inertia") {
    s.inertia_over_mass.setZero();
  } else if (name == "cg") {
    s.p_p_cg.setZero();
  } else if (name == "damping") {
    s.damping_time.setZero();
  } else if (name == "backlash") {
    s.backlash.setZero();
  } else if (name == "mount") {
    s.mount_rotation.setZero();
  } else if (name == "lever") {
    s.lever_arm.setZero();
  } else if (name == "time") {
    s.time_offset = 0.0;
  } else {
    return false;
  }
  return true;
}

const char* kUsage =
    "usage: consistency_benchmark [--scenario FILE] [--sensor FILE] [--seeds N] [--first-seed S] "
    "[--plant priors|drawing|as-built] "
    "[--as-built] [--zero-prior compliance,inertia,cg,damping,backlash,mount,lever,time] [--keep-imu] [--centred-play] "
    "[--profile]\n";

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path = HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml";
  std::string sensor, zero;
  experiments::ConsistencyOptions options;
  bool profile = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scenario" && i + 1 < argc) {
      scenario_path = argv[++i];
    } else if (a == "--sensor" && i + 1 < argc) {
      sensor = argv[++i];
    } else if (a == "--seeds" && i + 1 < argc) {
      options.seeds = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      options.first_seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--plant" && i + 1 < argc) {
      const std::string p = argv[++i];
      if (p == "priors") {
        options.plant = experiments::ConsistencyPlant::Priors;
      } else if (p == "drawing") {
        options.plant = experiments::ConsistencyPlant::Drawing;
      } else if (p == "as-built") {
        options.plant = experiments::ConsistencyPlant::AsBuilt;
      } else {
        std::fprintf(stderr, "consistency_benchmark: --plant: expected priors, drawing or as-built, got '%s'\n",
                     p.c_str());
        return 2;
      }
    } else if (a == "--as-built") {
      options.plant = experiments::ConsistencyPlant::AsBuilt;
    } else if (a == "--zero-prior" && i + 1 < argc) {
      zero = argv[++i];
    } else if (a == "--centred-play") {
      options.draw_backlash_offset = false;
    } else if (a == "--keep-imu") {
      options.draw_imu = false;
    } else if (a == "--profile") {
      profile = true;
    } else if (a.rfind("--benchmark_min_time", 0) == 0) {
      options.seeds = 2;  // the brief CI run: two seeds, the same code path
    } else {
      std::fprintf(stderr, "consistency_benchmark: unknown argument '%s'\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (options.seeds < 1) {
    std::fprintf(stderr, "consistency_benchmark: --seeds must be >= 1\n");
    return 2;
  }
  try {
    io::ScenarioConfig config = io::loadScenario(scenario_path);
    if (!config.hexapod) {
      std::fprintf(stderr, "consistency_benchmark: %s: key 'kind': needs a hexapod scenario\n", scenario_path.c_str());
      return 2;
    }
    if (!sensor.empty()) io::replaceSensor(&config, sensor);
    const sim::HexapodScenario& scenario = *config.hexapod;
    fusion::CorrectorOptions corrector = experiments::consistencyCorrectorOptions(scenario, options.plant);
    std::stringstream names(zero);
    for (std::string name; std::getline(names, name, ',');) {
      if (!zeroPrior(name, &corrector.machine)) {
        std::fprintf(stderr, "consistency_benchmark: --zero-prior: unknown prior '%s'\n%s", name.c_str(), kUsage);
        return 2;
      }
    }
    experiments::ConsistencyFigures f;
    std::string why;
    if (!experiments::checkConsistency(scenario, corrector, options, &f, &why)) {
      std::fprintf(stderr, "consistency_benchmark: %s\n", why.c_str());
      return 1;
    }
    const char* plant = options.plant == experiments::ConsistencyPlant::Priors
                            ? "drawn per seed from the filter's priors"
                        : options.plant == experiments::ConsistencyPlant::Drawing
                            ? "built to the drawing, mount / lever arm / time offset priors zeroed"
                            : "as built (plant file), honest priors";
    std::printf("consistency of the estimator: %s, IMU %s, %d seeds, plant %s%s%s\n", config.name.c_str(),
                config.sensor_path.c_str(), options.seeds, plant,
                zero.empty() ? "" : ", priors zeroed: ", zero.c_str());
    std::printf("rest-hold cycles %.1f %%\n", 100.0 * f.rest_fraction);
    std::printf("mean NEES (6-D pose)  %8.3f   95 %% band [%.3f, %.3f]  %-7s  rest %8.3f  moving %8.3f\n", f.nees,
                f.nees_lo, f.nees_hi, f.neesInside() ? "inside" : "OUTSIDE", f.nees_rest, f.nees_moving);
    for (int i = 0; i < 6; ++i) {
      std::printf("mean NIS strut %d      %8.3f   95 %% band [%.3f, %.3f]  %-7s  rest %8.3f  moving %8.3f\n", i + 1,
                  f.nis[i], f.nis_lo, f.nis_hi, f.nisInside(i) ? "inside" : "OUTSIDE", f.nis_rest[i], f.nis_moving[i]);
    }
    if (profile) {
      const size_t bin = static_cast<size_t>(0.1 * scenario.sample_rate_hz);
      for (size_t k = 0; k < f.nees_by_cycle.size(); k += bin) {
        double s = 0.0;
        size_t n = 0;
        for (size_t j = k; j < std::min(k + bin, f.nees_by_cycle.size()); ++j, ++n) s += f.nees_by_cycle[j];
        std::printf("t %5.2f s  mean NEES %8.3f\n", (k + 1) / scenario.sample_rate_hz, s / n);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consistency_benchmark: %s\n", e.what());
    return 2;
  }
  return 0;
}
