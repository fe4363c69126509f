// hexapose paper: section 4 of the paper on simulated strut-100mm runs. Every row reduces the
// same runs; the error model comes from the scenario and sensor files (see their `source`).
//   (1) no correction: the sensor's static zero taken at power-on (mean of the first 10 s of
//       the zero-input record) removed, trapezoid, nothing else
//   (2) (1) + velocity reconstruction, eqs. (8)-(9) over the record (it starts and ends at rest)
//   (3) FIR + bias removal with the drift model fitted (bias-fit) to the zero-input record
//       + reconstruction: the paper's full chain
//   (4) FIR + bias model + the Kalman/RTS smoother with the rest periods as zero velocity
//   (5) (4) + the encoder fused (encoder-aided smoother)
//   (6) the encoder alone
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include "common.hpp"
#include "hexapose/imu/bias_model.hpp"
#include "hexapose/imu/fir.hpp"
#include "hexapose/imu/reconstruct.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/sim/strut_bed.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

namespace fs = std::filesystem;

struct PaperOptions {
  std::string scenario = configPath("scenarios/strut-100mm.yaml");
  std::optional<int> runs;
  std::optional<long long> seed;
  std::string plots, json, ablate;
};

// Terms of the error model that --ablate can switch off (comma-separated).
const char* kTerms =
    "scale_factor, cross_axis, misalignment, noise, bias_instability, random_walk, drift, band_limit, adc, "
    "vibration, backlash, encoder_resolution";

void ablate(const std::string& list, sim::StrutBedScenario* s) {
  std::stringstream in(list);
  std::string term;
  while (std::getline(in, term, ',')) {
    imu::SensorModel& m = s->accelerometer;
    imu::AxisErrors& e = m.axis[0];
    if (term == "scale_factor") {
      m.scale_misalignment.diagonal().setZero();
    } else if (term == "cross_axis") {
      const Eigen::Vector3d d = m.scale_misalignment.diagonal();
      m.scale_misalignment = d.asDiagonal();
    } else if (term == "misalignment") {
      m.mount_rotation.setZero();
    } else if (term == "noise") {
      e.white_density = 0.0;
    } else if (term == "bias_instability") {
      e.bias_instability = 0.0;
    } else if (term == "random_walk") {
      e.random_walk = 0.0;
    } else if (term == "drift") {
      e.drift_c1 = 0.0;
    } else if (term == "band_limit") {
      m.band_limit_hz = 0.0;
    } else if (term == "adc") {
      m.voltage.adc_bits = 0;
      m.quantisation = 0.0;
    } else if (term == "vibration") {
      s->vibration.clear();
    } else if (term == "backlash") {
      s->encoder.backlash = 0.0;
    } else if (term == "encoder_resolution") {
      s->encoder.resolution = 0.0;
    } else {
      throw io::InputError("--ablate: unknown term '" + term + "' (terms: " + kTerms + ")");
    }
  }
}

struct Row {
  int row;
  std::string method;
  std::optional<double> paper_mm;
  double sum_sq = 0.0, end_sq = 0.0, high_sq = 0.0, rest_sq = 0.0;
  size_t count = 0, runs = 0, high_count = 0, rest_count = 0;
  double rms() const { return std::sqrt(sum_sq / static_cast<double>(count)); }
  double endRms() const { return std::sqrt(end_sq / static_cast<double>(runs)); }
  double highRms() const { return std::sqrt(high_sq / static_cast<double>(high_count)); }
  double restRms() const { return std::sqrt(rest_sq / static_cast<double>(rest_count)); }
};

// Adds one run's error e = estimate - truth to the row: all samples, the end, the band above
// ~20 Hz (e minus its zero-phase 20 Hz low-pass, edges dropped) and the final rest.
void accumulate(Row* row, const std::vector<double>& e, const imu::FirFilter& lp20, size_t rest_from) {
  for (double v : e) row->sum_sq += v * v;
  row->count += e.size();
  row->end_sq += e.back() * e.back();
  ++row->runs;
  std::vector<double> low(e.size());
  if (imu::applyZeroPhase(lp20, e, low).ok()) {
    const size_t m = lp20.delaySamples();
    for (size_t k = m; k + m < e.size(); ++k) {
      const double h = e[k] - low[k];
      row->high_sq += h * h;
      ++row->high_count;
    }
  }
  for (size_t k = rest_from; k < e.size(); ++k) {
    row->rest_sq += e[k] * e[k];
    ++row->rest_count;
  }
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

int runPaper(const PaperOptions& o) {
  io::ScenarioConfig c = io::loadScenario(o.scenario);
  if (!c.strut_bed) io::throwAt(o.scenario, 0, "paper needs a strut-test-bed scenario");
  sim::StrutBedScenario s = *c.strut_bed;
  if (!o.ablate.empty()) ablate(o.ablate, &s);
  std::string why;
  if (!s.isValid(&why)) io::throwAt(o.scenario, 0, "after --ablate: " + why);
  const int runs = o.runs.value_or(c.runs);
  if (runs < 1 || runs > 1000) throw io::InputError("--runs: expected 1..1000, got " + std::to_string(runs));
  if (o.seed && *o.seed < 0) throw io::InputError("--seed: expected a seed >= 0");
  const uint64_t seed = o.seed ? static_cast<uint64_t>(*o.seed) : c.seed;

  // The zero-input record (2 h at 1 Hz from power-on) and its drift model, eq. (2).
  const sim::ZeroInputRecord zero = sim::simulateZeroInput(
      s.accelerometer, imu::Vec3(0, 0, s.gravity), s.zero_input_duration, s.zero_input_rate_hz, sim::runSeed(seed, -1));
  std::vector<double> za(zero.t.size());
  for (size_t i = 0; i < za.size(); ++i) za[i] = zero.value[i].x();
  const imu::BiasFitSummary fit = imu::fitBiasModel(zero.t, za);
  if (!fit.usable()) {
    std::fprintf(stderr, "hexapose paper: bias fit of the zero-input record failed: %s\n", fit.message.c_str());
    return 1;
  }
  double static_zero = 0.0;
  size_t n0 = 0;
  for (size_t i = 0; i < zero.t.size() && zero.t[i] < 10.0; ++i, ++n0) static_zero += za[i];
  static_zero /= static_cast<double>(std::max<size_t>(n0, 1));

  imu::FirFilter lp20;
  {
    imu::FirDesignOptions f;
    f.sample_rate_hz = s.sample_rate_hz;
    f.cutoff_hz = 20.0;
    f.transition_hz = 10.0;
    f.stopband_attenuation_db = 60.0;
    if (!imu::designLowPassFir(f, &lp20).ok()) return 1;
  }
  std::vector<Row> rows = {{1, "no correction", 8.3},
                           {2, "velocity reconstruction (eqs. 8-9)", 4.2},
                           {3, "FIR + bias model + reconstruction", 3.4},
                           {4, "smoother (Kalman + RTS, rest = zero velocity)", std::nullopt},
                           {5, "encoder-aided smoother", std::nullopt},
                           {6, "encoder alone", std::nullopt}};

  // Options shared by the rows: the sensor file gives the smoother's noise model.
  const imu::AxisErrors& e = s.accelerometer.axis[0];
  imu::ReduceOptions base;
  base.smoother.accel_noise_density = std::max(e.white_density, 1e-7);
  double rw2 = e.random_walk * e.random_walk;
  if (e.bias_instability > 0.0 && e.correlation_time > 0.0)
    rw2 += 2.0 * e.bias_instability * e.bias_instability / e.correlation_time;
  base.smoother.bias_random_walk = std::sqrt(rw2);
  const double enc_sigma =
      std::sqrt(s.encoder.resolution * s.encoder.resolution / 12.0 + 0.25 * s.encoder.backlash * s.encoder.backlash);

  std::vector<std::vector<double>> plot;  // run 1: t, v_true, x_true, v1..v3, x1..x6
  for (int run = 0; run < runs; ++run) {
    const sim::StrutRunResult r = sim::runStrutTestBed(s, seed, run);
    if (!r.summary.ok()) {
      std::fprintf(stderr, "hexapose paper: run %d: %s\n", run + 1, r.summary.message.c_str());
      return 1;
    }
    const size_t n = r.t.size();
    std::vector<double> x_true(n);
    for (size_t k = 0; k < n; ++k) x_true[k] = r.x[k] - r.x[0];
    const size_t rest_from =
        static_cast<size_t>((s.rest_before + sim::Profile(s.distance, s.profile).duration() + 0.5) * s.sample_rate_hz);
    std::vector<double> a1(n);
    for (size_t k = 0; k < n; ++k) a1[k] = r.accel[k] - static_zero;
    imu::BiasModel bias = fit.model;
    bias.t0 -= r.time_since_power_on;  // the run's clock
    std::vector<double> enc(n);
    for (size_t k = 0; k < n; ++k) enc[k] = r.encoder[k] - r.encoder[0];

    std::vector<imu::ReduceResult> results(5);
    for (int i = 0; i < 5; ++i) {
      imu::ReduceOptions ro = base;
      ro.filter = i >= 2;
      ro.remove_bias_model = i >= 2;
      ro.bias_model = bias;
      if (i >= 3) ro.sensor_delay_s = imu::butterworth2GroupDelay(s.accelerometer.band_limit_hz);
      ro.method = i == 0 ? imu::ReconstructionMethod::None
                         : (i <= 2 ? imu::ReconstructionMethod::Linear : imu::ReconstructionMethod::Smoother);
      std::vector<double> encoder;
      if (i == 4) {
        encoder = enc;
        ro.smoother.estimate_scale_factor = true;
        ro.smoother.initial_position_sigma = 1e-3;
        ro.smoother.encoder_sigma = std::max(enc_sigma, 1e-6);
        ro.smoother.encoder_compliance_hz = s.mode_hz;
      }
      results[i] = imu::reduceMotion({r.t, i < 2 ? a1 : r.accel, encoder}, ro);
      if (!results[i].ok()) {
        std::fprintf(stderr, "hexapose paper: run %d, row %d: %s\n", run + 1, i + 1, results[i].message.c_str());
        return 1;
      }
      std::vector<double> err(n);
      for (size_t k = 0; k < n; ++k) err[k] = results[i].x[k] - x_true[k];
      accumulate(&rows[i], err, lp20, rest_from);
    }
    std::vector<double> err(n);
    for (size_t k = 0; k < n; ++k) err[k] = enc[k] - x_true[k];
    accumulate(&rows[5], err, lp20, rest_from);
    if (run == 0) {
      plot = {r.t,          r.v,          x_true,       results[0].v, results[1].v, results[2].v,
              results[0].x, results[1].x, results[2].x, results[3].x, results[4].x, enc};
    }
  }

  // The table.
  std::printf("hexapose paper: scenario %s, %d runs, seed %llu%s\n", c.name.c_str(), runs,
              static_cast<unsigned long long>(seed), o.ablate.empty() ? "" : (", ablated: " + o.ablate).c_str());
  std::printf("bias model fitted to the zero-input record: C0 = %.6g m/s^2, C1 = %.4g m/s^2, T = %.6g s (%s)\n",
              fit.model.c0, fit.model.c1, fit.model.time_constant, imu::toString(fit.status));
  std::printf("%-4s %-48s %12s %12s %10s %12s %10s\n", "row", "method", "rms [mm]", "end rms [mm]", "vs row 1",
              "paper [mm]", "paper vs 1");
  const double r1 = rows[0].rms();
  for (const Row& row : rows) {
    const double red = 100.0 * (1.0 - row.rms() / r1);
    char paper[32] = "-", paper_red[32] = "-";
    if (row.paper_mm) {
      std::snprintf(paper, sizeof paper, "%.1f", *row.paper_mm);
      if (row.row > 1) std::snprintf(paper_red, sizeof paper_red, "%+.0f %%", -100.0 * (1.0 - *row.paper_mm / 8.3));
    }
    std::printf("%-4d %-48s %12.4f %12.4f %+9.1f%% %12s %10s\n", row.row, row.method.c_str(), 1e3 * row.rms(),
                1e3 * row.endRms(), row.row == 1 ? 0.0 : -red, paper, paper_red);
  }
  const Row& r3 = rows[2];
  const Row& r4 = rows[3];
  const Row& r5 = rows[4];
  const Row& enc_row = rows[5];
  std::printf("targets:\n");
  std::printf("  row 2 reduces row 1 by %.1f %% (paper 49 %%): %s\n", 100.0 * (1.0 - rows[1].rms() / r1),
              rows[1].rms() <= 0.51 * r1 ? "met" : "NOT met");
  std::printf("  row 3 reduces row 1 by %.1f %% (paper 59 %%): %s\n", 100.0 * (1.0 - r3.rms() / r1),
              r3.rms() <= 0.41 * r1 ? "met" : "NOT met");
  std::printf("  row 4 / row 3 = %.3f (target <= 0.5): %s\n", r4.rms() / r3.rms(),
              r4.rms() <= 0.5 * r3.rms() ? "met" : "NOT met");
  std::printf(
      "  encoder static accuracy (rms over the final rest) = %.2f um; row 5 rms = %.2f um = %.2f x (target "
      "<= 1.5): %s\n",
      1e6 * enc_row.restRms(), 1e6 * r5.rms(), r5.rms() / enc_row.restRms(),
      r5.rms() <= 1.5 * enc_row.restRms() ? "met" : "NOT met");
  std::printf("  above 20 Hz: row 5 rms = %.3f um, encoder alone = %.3f um, ratio %.4f (target <= 0.1): %s\n",
              1e6 * r5.highRms(), 1e6 * enc_row.highRms(), r5.highRms() / enc_row.highRms(),
              r5.highRms() <= 0.1 * enc_row.highRms() ? "met" : "NOT met");

  if (!o.json.empty()) {
    std::ofstream j(o.json);
    j << "[\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& row = rows[i];
      j << "  {\"row\": " << row.row << ", \"method\": \"" << row.method << "\", \"rms_m\": " << jsonNumber(row.rms())
        << ", \"end_rms_m\": " << jsonNumber(row.endRms())
        << ", \"paper_rms_m\": " << (row.paper_mm ? jsonNumber(*row.paper_mm * 1e-3) : "null") << "}"
        << (i + 1 < rows.size() ? "," : "") << "\n";
    }
    j << "]\n";
    j.close();
    if (!j) io::throwAt(o.json, 0, "cannot write");
  }
  if (!o.plots.empty()) {
    fs::create_directories(o.plots);
    {
      io::CsvWriter w((fs::path(o.plots) / "run1.csv").string(),
                      {"t", "v_true", "x_true", "v_none", "v_linear", "v_full", "x_none", "x_linear", "x_full",
                       "x_smoother", "x_encoder_aided", "x_encoder"},
                      {"hexapose paper: run 1 of " + c.name + " (m/s, m)"});
      for (size_t k = 0; k < plot[0].size(); ++k) {
        for (const auto& col : plot) w << col[k];
        w.endRow();
      }
      w.close();
    }
    {
      io::CsvWriter w((fs::path(o.plots) / "rms.csv").string(), {"row", "rms_m", "end_rms_m", "paper_rms_m"});
      for (const Row& row : rows) {
        w << row.row << row.rms() << row.endRms() << (row.paper_mm ? *row.paper_mm * 1e-3 : -1.0);
        w.endRow();
      }
      w.close();
    }
    const std::string script = (shippedDir(ShippedData::Plots) / "paper_plots.py").string();
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + o.plots + "'";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "hexapose paper: the plot script failed: %s\n", cmd.c_str());
      return 1;
    }
    std::printf("figures in %s\n", o.plots.c_str());
  }
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<PaperOptions>();
  sub.add_option("--scenario", o->scenario, "strut test-bed scenario YAML")->capture_default_str();
  sub.add_option("--runs", o->runs, "number of runs (default: the scenario's, 20)");
  sub.add_option("--seed", o->seed, "random seed (default: the scenario's)");
  sub.add_option("--plots", o->plots, "folder for PNG figures like the paper's figures 6-9 (matplotlib)");
  sub.add_option("--json", o->json, "rows as JSON: [{row, method, rms_m, end_rms_m, paper_rms_m}]");
  sub.add_option("--ablate", o->ablate, std::string("switch error terms off (comma-separated): ") + kTerms);
  return [o] { return runPaper(*o); };
}

const bool registered = registerSubcommand(
    {"paper", "Reproduce the paper's section 4 (RMS displacement error of each correction) on simulated runs", setup});

}  // namespace
}  // namespace hexapose::apps
