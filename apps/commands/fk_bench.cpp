// hexapose fk-bench: the forward-kinematics speed comparison (issue 3). Parses flags, loads the
// geometry, runs the harness of hexapose::fk_peers (fk_bench.hpp) and prints/writes the result
// (fk_bench_report.cpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "../alloc_count.hpp"
#include "cli_checks.hpp"
#include "cli_lists.hpp"
#include "fk_bench_report.hpp"
#include "hexapose/fk_peers/fk_bench.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct BenchCli {
  std::string geometry = configPath("hexapods/machine-tool.yaml");
  std::string modes_geometry = configPath("hexapods/general.yaml");
  int poses = 1000;
  std::uint64_t seed = 1;
  int rounds = 5;
  std::string solvers;
  std::string scenarios;
  std::string json;
  std::string csv;
  double imu_position = 0.5e-3;
  double imu_rotation = 0.5e-3;
  int modes_repeats = 3;
  bool no_modes = false;
};

int runBenchCli(const BenchCli& o) {
  const Geometry geometry = io::loadGeometry(o.geometry);
  fk_peers::ScenarioOptions so;
  so.poses = o.poses;
  so.seed = o.seed;
  so.imu_position = o.imu_position;
  so.imu_rotation = o.imu_rotation;
  std::string why;
  if (!so.isValid(&why)) throw io::InputError("--poses/--imu-position-error/--imu-rotation-error: " + why);
  fk_peers::BenchOptions bo;
  bo.rounds = o.rounds;
  if (allocationCountingEnabled()) bo.allocation_count = &allocationCount;
  if (!bo.isValid(&why)) throw io::InputError("--rounds: " + why);

  std::vector<std::unique_ptr<fk_peers::FkSolver>> owned;
  const auto names = o.solvers.empty()
                         ? std::vector<std::string>(fk_peers::solverNames().begin(), fk_peers::solverNames().end())
                         : splitList(o.solvers);
  if (names.empty()) throw io::InputError("--solvers: empty list (known: " + joinNames(fk_peers::solverNames()) + ")");
  for (const auto& name : names) {
    auto solver = fk_peers::makeSolver(name, geometry);
    if (!solver) {
      throw io::InputError("--solvers: unknown solver '" + name + "' (known: " + joinNames(fk_peers::solverNames()) +
                           ")");
    }
    owned.push_back(std::move(solver));
  }
  std::vector<fk_peers::FkSolver*> solvers;
  for (auto& s : owned) solvers.push_back(s.get());

  std::vector<fk_peers::Scenario> scenarios;
  if (o.scenarios.empty()) {
    const auto all = enumValues<fk_peers::Scenario>();
    scenarios.assign(all.begin(), all.end());
  } else {
    for (const auto& name : splitList(o.scenarios))
      scenarios.push_back(parseFlag<fk_peers::Scenario>("--scenarios", name));
  }

  const std::string machine = machineDescription();
  std::printf("hexapose fk-bench: geometry %s (%s), %d poses per scenario, seed %llu, %d timed rounds\n",
              geometry.name.c_str(), o.geometry.c_str(), o.poses, static_cast<unsigned long long>(o.seed), o.rounds);
  std::printf("machine: %s\nbuild: %s\n", machine.c_str(), buildFlags().c_str());
  std::printf(
      "timing: each solve between two steady_clock reads, %.0f ns clock overhead subtracted; median and p99 "
      "over poses x rounds\n",
      fk_peers::clockOverheadNs());
  std::printf(
      "success: claimed converged, pose within 1e-9 m and 1e-9 rad of the truth, lengths reproduced to "
      "1e-9 m; allocations %s\n",
      allocationCountingEnabled() ? "counted by malloc/new interposition" : "not counted (sanitizer build)");
  std::printf(
      "failures: the solver's own status per non-success; 'inaccurate:' lengths fit, pose within 1e-6 of the "
      "truth (ill-conditioned); 'other_solution:' lengths fit, another assembly mode; 'silent:' claimed "
      "converged but the lengths are not reproduced\n");

  std::vector<fk_peers::BenchResult> all;
  for (const auto scenario : scenarios) {
    const auto cases = fk_peers::makeScenario(geometry, scenario, so);
    auto results = fk_peers::runBench(geometry, solvers, scenario, cases, bo);
    printBenchTable(results, scenarioHeading(scenario, so, cases.size()));
    if (scenario == fk_peers::Scenario::Stress) printFailureExamples(results);
    all.insert(all.end(), results.begin(), results.end());
  }

  std::optional<fk_peers::ModesBenchResult> modes;
  if (!o.no_modes) {
    const Geometry general = io::loadGeometry(o.modes_geometry);
    modes = fk_peers::benchAssemblyModes(general, general.T_b_p_home, AssemblyModeOptions{}, o.modes_repeats);
    std::printf(
        "\nall assembly modes of %s at the lengths of its home pose: %d found in %.1f ms (median of %d runs, "
        "%d Newton starts); home pose among them: %s\n",
        general.name.c_str(), modes->modes, modes->median_ms, o.modes_repeats, modes->starts,
        modes->found_reference ? "yes" : "NO");
  }
  if (!o.json.empty()) writeBenchJson(o.json, all, machine, geometry.name, modes, o.modes_geometry);
  if (!o.csv.empty()) writeBenchCsv(o.csv, all);
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<BenchCli>();
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML")->capture_default_str();
  // The numbers are checked here, so that a bad one is named by its flag alone: a negative
  // --seed wrapped to 2^64 - 1 and a --modes-repeats below 1 printed "median of 0 runs".
  sub.add_option("--poses", o->poses, "poses per scenario")
      ->capture_default_str()
      ->check(bound(1.0, false, "an integer"));
  sub.add_option("--seed", o->seed, "random seed of the poses and seeds")
      ->capture_default_str()
      ->check(bound(0.0, false, "a seed"));
  sub.add_option("--rounds", o->rounds, "timed passes over all poses")
      ->capture_default_str()
      ->check(bound(1.0, false, "an integer"));
  sub.add_option("--solvers", o->solvers, "comma list of solvers (default all): " + joinNames(fk_peers::solverNames()));
  sub.add_option("--scenarios", o->scenarios,
                 "comma list of scenarios (default all): " + enumChoices<fk_peers::Scenario>());
  sub.add_option("--json", o->json, "write the results as JSON to this file");
  sub.add_option("--csv", o->csv, "write the results as CSV to this file ('-' is stdout)");
  sub.add_option("--imu-position-error", o->imu_position, "imu scenario seed error [m]")
      ->capture_default_str()
      ->check(finiteBound(0.0, false, "a seed error [m]"));  // 0: the true pose as seed
  sub.add_option("--imu-rotation-error", o->imu_rotation, "imu scenario seed error [rad]")
      ->capture_default_str()
      ->check(finiteBound(0.0, false, "a seed error [rad]"));
  sub.add_option("--modes-geometry", o->modes_geometry, "geometry whose assembly modes are counted and timed")
      ->capture_default_str();
  sub.add_option("--modes-repeats", o->modes_repeats, "timed runs of the assembly-mode search")
      ->capture_default_str()
      ->check(bound(1.0, false, "an integer"));
  sub.add_flag("--no-modes", o->no_modes, "skip the assembly-mode count");
  return [o] { return runBenchCli(*o); };
}

const bool registered = registerSubcommand(
    {"fk-bench",
     "Forward-kinematics speed comparison: hexapose's Newton against Ceres, KINSOL, MINPACK hybrj and the "
     "roll/pitch/yaw Newton of CNC modules, on the same poses and seeds (tracking, cold, imu, stress)",
     setup});

}  // namespace
}  // namespace hexapose::apps
