#include "fk_bench_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"

#ifndef HEXAPOSE_BUILD_FLAGS
#define HEXAPOSE_BUILD_FLAGS "unknown"
#endif

namespace hexapose::apps {
namespace {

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

nlohmann::ordered_json optionalNumber(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

std::string machineDescription() {
  return cpuModel() + ", " + std::to_string(std::thread::hardware_concurrency()) + " logical CPUs";
}

std::string buildFlags() {
  std::string flags = HEXAPOSE_BUILD_FLAGS;
#if defined(HEXAPOSE_SANITIZE) || defined(__SANITIZE_ADDRESS__)
  flags += " (sanitizers on)";
#endif
  return flags;
}

void printBenchTable(const std::vector<fk_peers::BenchResult>& results, const std::string& heading) {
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

void printFailureExamples(const std::vector<fk_peers::BenchResult>& results) {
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

void writeBenchJson(const std::string& path, const std::vector<fk_peers::BenchResult>& results,
                    const std::string& machine, const std::string& geometry,
                    const std::optional<fk_peers::ModesBenchResult>& modes, const std::string& modes_geometry) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& r : results) {
    nlohmann::ordered_json statuses = nlohmann::ordered_json::object();
    for (const auto& st : r.failure_statuses) statuses[st.detail] = st.count;
    rows.push_back({{"solver", r.solver},
                    {"scenario", r.scenario},
                    {"solves", r.solves},
                    {"median_us", r.median_us},
                    {"p99_us", r.p99_us},
                    {"mean_iterations", r.mean_iterations},
                    {"max_iterations", r.max_iterations},
                    {"success_rate", r.success_rate},
                    {"worst_position_error_m", r.worst_position_error_m},
                    {"worst_rotation_error_rad", r.worst_rotation_error_rad},
                    {"worst_length_residual_m", r.worst_length_residual_m},
                    {"allocations_per_solve", optionalNumber(r.allocations_per_solve)},
                    {"ratio_to_hexapose", optionalNumber(r.ratio_to_hexapose)},
                    {"reported_failures", r.reported_failures},
                    {"inaccurate", r.inaccurate},
                    {"other_solutions", r.other_solutions},
                    {"silent_failures", r.silent_failures},
                    {"failure_statuses", statuses}});
  }
  nlohmann::ordered_json j = {{"machine", machine}, {"build", buildFlags()}, {"geometry", geometry}, {"results", rows}};
  if (modes) {
    j["assembly_modes"] = {{"geometry", modes_geometry},
                           {"modes", modes->modes},
                           {"median_ms", modes->median_ms},
                           {"starts", modes->starts},
                           {"found_home", modes->found_reference}};
  }
  std::ofstream out(path);
  if (!out) throw io::InputError(path + ": cannot open for writing (--json)");
  out << j.dump(2) << "\n";
  if (!out) throw io::InputError(path + ": write failed (--json)");
}

void writeBenchCsv(const std::string& path, const std::vector<fk_peers::BenchResult>& results) {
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

}  // namespace hexapose::apps
