// hexapose paper: flags -> experiments::runPaper (experiments/paper.hpp: the section-4 rows on
// simulated strut-100mm runs) -> the table, the targets, JSON, CSV and figures.
#include "hexapose/experiments/paper.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli_lists.hpp"
#include "common.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "plot_script.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

namespace fs = std::filesystem;
namespace ex = experiments;

struct PaperCli {
  std::string scenario = configPath("scenarios/strut-100mm.yaml");
  std::optional<int> runs;
  std::optional<long long> seed;
  std::string plots, json, ablate;
};

void printRows(const std::vector<ex::PaperRow>& rows) {
  std::printf("%-4s %-48s %12s %12s %10s %12s %10s\n", "row", "method", "rms [mm]", "end rms [mm]", "vs row 1",
              "paper [mm]", "paper vs 1");
  const double r1 = rows[0].rms_m, paper1 = *rows[0].paper_rms_m;
  for (const ex::PaperRow& row : rows) {
    char paper[32] = "-", paper_red[32] = "-";
    if (row.paper_rms_m) {
      std::snprintf(paper, sizeof paper, "%.1f", 1e3 * *row.paper_rms_m);
      if (row.row > 1)
        std::snprintf(paper_red, sizeof paper_red, "%+.0f %%", -100.0 * (1.0 - *row.paper_rms_m / paper1));
    }
    std::printf("%-4d %-48s %12.4f %12.4f %+9.1f%% %12s %10s\n", row.row, row.method.c_str(), 1e3 * row.rms_m,
                1e3 * row.end_rms_m, row.row == 1 ? 0.0 : -100.0 * (1.0 - row.rms_m / r1), paper, paper_red);
  }
}

void printTargets(const std::vector<ex::PaperRow>& rows) {
  const ex::PaperTargets t = ex::paperTargets(rows);
  const auto met = [](bool m) { return m ? "met" : "NOT met"; };
  std::printf("targets:\n");
  std::printf("  row 2 reduces row 1 by %.1f %% (paper 49 %%): %s\n", 100.0 * t.row2_reduction, met(t.row2_met));
  std::printf("  row 3 reduces row 1 by %.1f %% (paper 59 %%): %s\n", 100.0 * t.row3_reduction, met(t.row3_met));
  std::printf("  row 4 / row 3 = %.3f (target <= 0.5): %s\n", t.row4_over_row3, met(t.row4_met));
  std::printf(
      "  encoder static accuracy (rms over the final rest) = %.2f um; row 5 rms = %.2f um = %.2f x (target "
      "<= 1.5): %s\n",
      1e6 * t.encoder_rest_rms_m, 1e6 * rows[4].rms_m, t.row5_over_encoder, met(t.row5_met));
  std::printf("  above 20 Hz: row 5 rms = %.3f um, encoder alone = %.3f um, ratio %.4f (target <= 0.1): %s\n",
              1e6 * rows[4].high_rms_m, 1e6 * rows[5].high_rms_m, t.high_ratio, met(t.high_met));
}

void writeJson(const std::string& path, const std::vector<ex::PaperRow>& rows) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const ex::PaperRow& row : rows) {
    j.push_back({{"row", row.row},
                 {"method", row.method},
                 {"rms_m", row.rms_m},
                 {"end_rms_m", row.end_rms_m},
                 {"paper_rms_m", row.paper_rms_m ? nlohmann::ordered_json(*row.paper_rms_m) : nullptr}});
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  out.close();
  if (!out) io::throwAt(path, 0, "cannot write");
}

void writePlotData(const std::string& dir, const std::string& name, const ex::PaperResult& r) {
  makeOutputDir(dir);
  io::CsvWriter run((fs::path(dir) / "run1.csv").string(), r.first_run.columns(),
                    {"hexapose paper: run 1 of " + name + " (m/s, m)"});
  const auto series = r.first_run.series();
  for (size_t k = 0; k < r.first_run.t.size(); ++k) {
    for (const auto* col : series) run << (*col)[k];
    run.endRow();
  }
  run.close();
  io::CsvWriter rms((fs::path(dir) / "rms.csv").string(), {"row", "rms_m", "end_rms_m", "paper_rms_m"});
  for (const ex::PaperRow& row : r.rows) {
    rms << row.row << row.rms_m << row.end_rms_m << row.paper_rms_m.value_or(-1.0);
    rms.endRow();
  }
  rms.close();
}

int runPaperCli(const PaperCli& o) {
  const io::ScenarioConfig c = io::loadScenario(o.scenario);
  if (!c.strut_bed) io::throwAt(o.scenario, 0, "paper needs a strut-test-bed scenario");
  sim::StrutBedScenario s = *c.strut_bed;
  for (const std::string& term : splitList(o.ablate)) {
    if (!ex::ablateTerm(term, &s)) {
      throw io::InputError("--ablate: unknown term '" + term + "' (terms: " + joinNames(ex::ablationTerms()) + ")");
    }
  }
  std::string why;
  if (!s.isValid(&why)) io::throwAt(o.scenario, 0, "after --ablate: " + why);
  ex::PaperOptions po;
  po.runs = o.runs.value_or(c.runs);
  if (po.runs < 1 || po.runs > 1000) throw io::InputError("--runs: expected 1..1000, got " + std::to_string(po.runs));
  if (o.seed && *o.seed < 0) throw io::InputError("--seed: expected a seed >= 0");
  po.seed = o.seed ? static_cast<uint64_t>(*o.seed) : c.seed;
  po.keep_first_run = !o.plots.empty();

  // The zero-input record (from power-on) and its drift model, eq. (2).
  const ex::PaperZeroInput zero = ex::paperZeroInput(s, po.seed);
  const imu::BiasFitSummary fit = imu::fitBiasModel(zero.t, zero.a);
  if (!fit.usable()) {
    std::fprintf(stderr, "hexapose paper: bias fit of the zero-input record failed: %s\n", fit.message.c_str());
    return 1;
  }
  const ex::PaperResult r = ex::runPaper(s, fit.model, ex::powerOnZero(zero, po.power_on_window_s), po);
  if (!r.ok()) {
    std::fprintf(stderr, "hexapose paper: %s\n", r.message.c_str());
    return 1;
  }
  std::printf("hexapose paper: scenario %s, %d runs, seed %llu%s\n", c.name.c_str(), po.runs,
              static_cast<unsigned long long>(po.seed), o.ablate.empty() ? "" : (", ablated: " + o.ablate).c_str());
  std::printf("bias model fitted to the zero-input record: C0 = %.6g m/s^2, C1 = %.4g m/s^2, T = %.6g s (%s)\n",
              fit.model.c0, fit.model.c1, fit.model.time_constant, imu::toString(fit.status));
  printRows(r.rows);
  printTargets(r.rows);
  if (!o.json.empty()) writeJson(o.json, r.rows);
  if (!o.plots.empty()) {
    writePlotData(o.plots, c.name, r);
    if (!runPlotScript("hexapose paper", "paper_plots.py", o.plots)) return 1;
    std::printf("figures in %s\n", o.plots.c_str());
  }
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<PaperCli>();
  sub.add_option("--scenario", o->scenario, "strut test-bed scenario YAML")->capture_default_str();
  sub.add_option("--runs", o->runs, "number of runs (default: the scenario's, 20)");
  sub.add_option("--seed", o->seed, "random seed (default: the scenario's)");
  sub.add_option("--plots", o->plots, "folder for PNG figures like the paper's figures 6-9 (matplotlib)");
  sub.add_option("--json", o->json, "rows as JSON: [{row, method, rms_m, end_rms_m, paper_rms_m}]");
  sub.add_option("--ablate", o->ablate,
                 "switch error terms off (comma-separated): " + joinNames(experiments::ablationTerms()));
  return [o] { return runPaperCli(*o); };
}

const bool registered = registerSubcommand(
    {"paper", "Reproduce the paper's section 4 (RMS displacement error of each correction) on simulated runs", setup});

}  // namespace
}  // namespace hexapose::apps
