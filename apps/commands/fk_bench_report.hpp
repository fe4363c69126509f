#pragma once
/// What `hexapose fk-bench` prints and writes (docs/formats.md section 14): the per-scenario
/// tables, the failure examples, the JSON document and the CSV rows of fk_peers::runBench.
#include <optional>
#include <string>
#include <vector>

#include "hexapose/fk_peers/fk_bench.hpp"

namespace hexapose::apps {

/// "CPU model, N logical CPUs" from /proc/cpuinfo.
std::string machineDescription();
/// Compiler, build type and flags of this binary ("(sanitizers on)" appended in such builds).
std::string buildFlags();

std::string scenarioHeading(fk_peers::Scenario s, const fk_peers::ScenarioOptions& so, size_t cases);
void printBenchTable(const std::vector<fk_peers::BenchResult>& results, const std::string& heading);
void printFailureExamples(const std::vector<fk_peers::BenchResult>& results);

/// The `--json` document; non-finite numbers and unmeasured values are null.
void writeBenchJson(const std::string& path, const std::vector<fk_peers::BenchResult>& results,
                    const std::string& machine, const std::string& geometry,
                    const std::optional<fk_peers::ModesBenchResult>& modes, const std::string& modes_geometry);
/// The `--csv` rows ('-' is stdout); nan where the JSON has null.
void writeBenchCsv(const std::string& path, const std::vector<fk_peers::BenchResult>& results);

}  // namespace hexapose::apps
