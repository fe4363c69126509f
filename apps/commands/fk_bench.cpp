// hexapose fk-bench: the forward-kinematics speed comparison (issue 3). Parses flags, loads the
// geometry, runs the harness of hexapose::fk_peers (fk_bench.hpp) and prints/writes the result.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../alloc_count.hpp"
#include "hexapose/fk_peers/fk_bench.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "subcommand.hpp"

#ifndef HEXAPOSE_BUILD_FLAGS
#define HEXAPOSE_BUILD_FLAGS "unknown"
#endif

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

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

std::string joined(std::span<const char* const> names) {
  std::string s;
  for (const char* n : names) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  }
  return "unknown CPU";
}

std::string buildFlags() {
  std::string flags = HEXAPOSE_BUILD_FLAGS;
#if defined(HEXAPOSE_SANITIZE) || defined(__SANITIZE_ADDRESS__)
  flags += " (sanitizers on)";
#endif
  return flags;
}

std::string number(double v, const char* format = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, format, v);
  return b;
}

std::string failureText(const fk_peers::BenchResult& r) {
  if (r.reported_failures + r.inaccurate + r.other_solutions + r.silent_failures == 0) return "-";
  std::string s;
  for (const auto& st : r.failure_statuses) s += (s.empty() ? "" : " ") + st.detail + "=" + std::to_string(st.count);
  return s;
}

void printTable(const std::vector<fk_peers::BenchResult>& results, const std::string& heading) {
  std::printf("\n%s\n", heading.c_str());
  std::printf("%-15s %9s %9s %7s %6s %8s %11s %11s %9s %7s  %s\n", "solver", "median_us", "p99_us", "mean_it", "max_it",
              "success", "worst_pos_m", "worst_rot", "alloc/sol", "ratio", "failures (native status=count)");
  for (const auto& r : results) {
    const std::string alloc = r.allocations_per_solve ? number(*r.allocations_per_solve, "%.1f") : "n/a";
    const std::string ratio = r.ratio_to_hexapose ? number(*r.ratio_to_hexapose, "%.2f") : "-";
    std::printf("%-15s %9.3f %9.3f %7.2f %6d %7.2f%% %11.2e %11.2e %9s %7s  %s\n", r.solver.c_str(), r.median_us,
                r.p99_us, r.mean_iterations, r.max_iterations, 100.0 * r.success_rate, r.worst_position_error_m,
                r.worst_rotation_error_rad, alloc.c_str(), ratio.c_str(), failureText(r).c_str());
  }
}

void printExamples(const std::vector<fk_peers::BenchResult>& results) {
  for (const auto& r : results) {
    for (const auto& e : r.examples) {
      std::printf(
          "  %s case %d (%s): %s, status %s (%s), position error %.2e m, rotation error %.2e rad, "
          "length residual %.2e m\n",
          r.solver.c_str(), e.case_index, fk_peers::toString(e.kind), fk_peers::toString(e.outcome),
          fk_peers::toString(e.status), e.detail, e.position_error_m, e.rotation_error_rad, e.length_residual_m);
    }
  }
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string optionalNumber(const std::optional<double>& v) { return v ? number(*v) : "null"; }

void writeJson(const std::string& path, const std::vector<fk_peers::BenchResult>& results, const std::string& machine,
               const std::string& geometry, const std::optional<fk_peers::ModesBenchResult>& modes,
               const std::string& modes_geometry) {
  std::ofstream out(path);
  if (!out) throw io::InputError(path + ": cannot open for writing (--json)");
  out << "{\n  \"machine\": " << jsonString(machine) << ",\n  \"build\": " << jsonString(buildFlags())
      << ",\n  \"geometry\": " << jsonString(geometry) << ",\n  \"results\": [\n";
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    out << "    {\"solver\": " << jsonString(r.solver) << ", \"scenario\": " << jsonString(r.scenario)
        << ", \"solves\": " << r.solves << ", \"median_us\": " << number(r.median_us)
        << ", \"p99_us\": " << number(r.p99_us) << ", \"mean_iterations\": " << number(r.mean_iterations)
        << ", \"max_iterations\": " << r.max_iterations << ", \"success_rate\": " << number(r.success_rate)
        << ", \"worst_position_error_m\": " << number(r.worst_position_error_m)
        << ", \"worst_rotation_error_rad\": " << number(r.worst_rotation_error_rad)
        << ", \"worst_length_residual_m\": " << number(r.worst_length_residual_m)
        << ", \"allocations_per_solve\": " << optionalNumber(r.allocations_per_solve)
        << ", \"ratio_to_hexapose\": " << optionalNumber(r.ratio_to_hexapose)
        << ", \"reported_failures\": " << r.reported_failures << ", \"inaccurate\": " << r.inaccurate
        << ", \"other_solutions\": " << r.other_solutions << ", \"silent_failures\": " << r.silent_failures
        << ", \"failure_statuses\": {";
    for (size_t k = 0; k < r.failure_statuses.size(); ++k) {
      out << (k ? ", " : "") << jsonString(r.failure_statuses[k].detail) << ": " << r.failure_statuses[k].count;
    }
    out << "}}" << (i + 1 < results.size() ? "," : "") << "\n";
  }
  out << "  ]";
  if (modes) {
    out << ",\n  \"assembly_modes\": {\"geometry\": " << jsonString(modes_geometry) << ", \"modes\": " << modes->modes
        << ", \"median_ms\": " << number(modes->median_ms) << ", \"starts\": " << modes->starts
        << ", \"found_home\": " << (modes->found_reference ? "true" : "false") << "}";
  }
  out << "\n}\n";
  if (!out) throw io::InputError(path + ": write failed (--json)");
}

void writeCsv(const std::string& path, const std::vector<fk_peers::BenchResult>& results) {
  io::CsvWriter out(
      path,
      {"solver", "scenario", "solves", "median_us", "p99_us", "mean_iterations", "max_iterations", "success_rate",
       "worst_position_error_m", "worst_rotation_error_rad", "worst_length_residual_m", "allocations_per_solve",
       "ratio_to_hexapose", "reported_failures", "inaccurate", "other_solutions", "silent_failures"},
      {"hexapose fk-bench; allocations_per_solve and ratio_to_hexapose are nan when not measured"});
  const double nan = std::nan("");
  for (const auto& r : results) {
    out.text(r.solver).text(r.scenario) << static_cast<double>(r.solves) << r.median_us << r.p99_us << r.mean_iterations
                                        << static_cast<double>(r.max_iterations) << r.success_rate
                                        << r.worst_position_error_m << r.worst_rotation_error_rad
                                        << r.worst_length_residual_m << r.allocations_per_solve.value_or(nan)
                                        << r.ratio_to_hexapose.value_or(nan) << static_cast<double>(r.reported_failures)
                                        << static_cast<double>(r.inaccurate) << static_cast<double>(r.other_solutions)
                                        << static_cast<double>(r.silent_failures);
    out.endRow();
  }
  out.close();
}

std::string scenarioHeading(fk_peers::Scenario s, const fk_peers::ScenarioOptions& so, size_t cases) {
  char b[256];
  switch (s) {
    case fk_peers::Scenario::Tracking:
      std::snprintf(b, sizeof b, "scenario tracking: %zu poses, seed = true pose moved by %.3g mm, %.3g mrad", cases,
                    so.tracking_position * 1e3, so.tracking_rotation * 1e3);
      break;
    case fk_peers::Scenario::Cold:
      std::snprintf(b, sizeof b, "scenario cold: %zu poses over home +-%.0f mm, +-%.0f deg, seed = home", cases,
                    so.cold_position * 1e3, so.cold_rotation * 180.0 / 3.141592653589793);
      break;
    case fk_peers::Scenario::Imu:
      std::snprintf(b, sizeof b, "scenario imu: %zu poses, seed = true pose + IMU error %.3g mm, %.3g mrad", cases,
                    so.imu_position * 1e3, so.imu_rotation * 1e3);
      break;
    case fk_peers::Scenario::Stress:
      std::snprintf(b, sizeof b,
                    "scenario stress: %zu poses, half within %.0f%% of the stroke limits (seed home), half near "
                    "singular (singular-value ratio %.0e..%.0e, seed as imu)",
                    cases, so.stress_edge_fraction * 100.0, so.stress_ratio_min, so.stress_ratio_max);
      break;
  }
  return b;
}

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
  if (names.empty()) throw io::InputError("--solvers: empty list (known: " + joined(fk_peers::solverNames()) + ")");
  for (const auto& name : names) {
    auto solver = fk_peers::makeSolver(name, geometry);
    if (!solver) {
      throw io::InputError("--solvers: unknown solver '" + name + "' (known: " + joined(fk_peers::solverNames()) + ")");
    }
    owned.push_back(std::move(solver));
  }
  std::vector<fk_peers::FkSolver*> solvers;
  for (auto& s : owned) solvers.push_back(s.get());

  std::vector<fk_peers::Scenario> scenarios;
  if (o.scenarios.empty()) {
    scenarios.assign(fk_peers::allScenarios().begin(), fk_peers::allScenarios().end());
  } else {
    for (const auto& name : splitList(o.scenarios)) {
      const auto s = fk_peers::scenarioFromString(name);
      if (!s) throw io::InputError("--scenarios: unknown scenario '" + name + "' (known: tracking, cold, imu, stress)");
      scenarios.push_back(*s);
    }
  }

  const std::string machine = cpuModel() + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs";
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
    printTable(results, scenarioHeading(scenario, so, cases.size()));
    if (scenario == fk_peers::Scenario::Stress) printExamples(results);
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
  if (!o.json.empty()) writeJson(o.json, all, machine, geometry.name, modes, o.modes_geometry);
  if (!o.csv.empty()) writeCsv(o.csv, all);
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<BenchCli>();
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML")->capture_default_str();
  sub.add_option("--poses", o->poses, "poses per scenario")->capture_default_str();
  sub.add_option("--seed", o->seed, "random seed of the poses and seeds")->capture_default_str();
  sub.add_option("--rounds", o->rounds, "timed passes over all poses")->capture_default_str();
  sub.add_option("--solvers", o->solvers, "comma list of solvers (default all): " + joined(fk_peers::solverNames()));
  sub.add_option("--scenarios", o->scenarios, "comma list of scenarios (default all): tracking, cold, imu, stress");
  sub.add_option("--json", o->json, "write the results as JSON to this file");
  sub.add_option("--csv", o->csv, "write the results as CSV to this file ('-' is stdout)");
  sub.add_option("--imu-position-error", o->imu_position, "imu scenario seed error [m]")->capture_default_str();
  sub.add_option("--imu-rotation-error", o->imu_rotation, "imu scenario seed error [rad]")->capture_default_str();
  sub.add_option("--modes-geometry", o->modes_geometry, "geometry whose assembly modes are counted and timed")
      ->capture_default_str();
  sub.add_option("--modes-repeats", o->modes_repeats, "timed runs of the assembly-mode search")->capture_default_str();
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
