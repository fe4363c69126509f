// hexapose estimate --closed-loop: flags -> experiments::runClosedLoop -> table, CSV, JSON, plots.
#include "closed_loop.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_checks.hpp"
#include "common.hpp"
#include "hexapose/experiments/closed_loop.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "plot_script.hpp"

namespace hexapose::apps {
namespace {

namespace fs = std::filesystem;

void printTable(const std::vector<experiments::TcpErrorRow>& table) {
  std::printf("TCP error of the machine, true TCP against the commanded TCP:\n\n");
  std::printf("| %-16s | %12s | %12s | %14s | %14s | %16s |\n", "row", "pos RMS [um]", "pos max [um]", "rot RMS [urad]",
              "rot max [urad]", "contour RMS [um]");
  std::printf("|%s|%s|%s|%s|%s|%s|\n", std::string(18, '-').c_str(), std::string(14, '-').c_str(),
              std::string(14, '-').c_str(), std::string(16, '-').c_str(), std::string(16, '-').c_str(),
              std::string(18, '-').c_str());
  for (const auto& r : table) {
    std::printf("| %-16s | %12.2f | %12.2f | %14.2f | %14.2f | %16.2f |\n", r.name.c_str(), r.pos_rms_m * 1e6,
                r.pos_max_m * 1e6, r.rot_rms_rad * 1e6, r.rot_max_rad * 1e6, r.contour_rms_m * 1e6);
  }
}

void writeJson(const std::string& path, const std::string& scenario, uint64_t seed,
               const experiments::ClosedLoopResult& r) {
  // NaN and infinity (an infinite margin: no feedback gain) are written as null.
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& row : r.table) {
    rows.push_back({{"estimate", row.name},
                    {"pos_rms_m", row.pos_rms_m},
                    {"pos_max_m", row.pos_max_m},
                    {"rot_rms_rad", row.rot_rms_rad},
                    {"rot_max_rad", row.rot_max_rad},
                    {"contour_rms_m", row.contour_rms_m}});
  }
  const nlohmann::ordered_json j = {
      {"scenario", scenario},
      {"seed", seed},
      {"machine", r.machine.source},
      {"margins",
       {{"gain_margin_db", r.margins.gain_margin_db},
        {"gain_margin_hz", r.margins.gain_margin_hz},
        {"phase_margin_deg", r.margins.phase_margin_deg},
        {"phase_margin_hz", r.margins.phase_margin_hz}}},
      {"speed_x_real_time",
       {{"open_loop", r.open_loop_speed_cpu}, {"closed_loop", r.closed_loop_speed_cpu}, {"clock", "cpu"}}},
      {"rows", rows}};
  std::ofstream out(path);
  if (!out) throw io::InputError(path + ": cannot open for writing");
  out << j.dump(2) << "\n";
  out.close();
  if (!out) throw io::InputError(path + ": cannot write");
}

void writeCsv(const std::string& path, const experiments::ClosedLoopResult& r, const Vec3& p_p_tcp) {
  io::CsvWriter w(
      path,
      {"t", "x_cmd", "y_cmd", "z_cmd", "x_uncorrected", "y_uncorrected", "z_uncorrected", "x_corrected", "y_corrected",
       "z_corrected", "err_uncorrected", "err_corrected", "dl1", "dl2", "dl3", "dl4", "dl5", "dl6"},
      {"hexapose estimate --closed-loop: commanded, uncorrected (open loop) and corrected (closed loop) "
       "true TCP in b (m), their distance from the commanded TCP (m), the strut corrections in effect (m)"});
  const auto& c = r.closed_loop;
  const auto& u = r.open_loop;
  for (size_t i = 0; i < c.t.size(); ++i) {
    const Vec3 cmd = c.T_b_p_commanded[i].act(p_p_tcp);
    const Vec3 unc = i < u.T_b_tcp.size() ? u.T_b_tcp[i].p : Vec3::Constant(std::nan(""));
    const Vec3 cor = c.T_b_tcp[i].p;
    w << c.t[i] << cmd.x() << cmd.y() << cmd.z() << unc.x() << unc.y() << unc.z() << cor.x() << cor.y() << cor.z()
      << (unc - cmd).norm() << (cor - cmd).norm();
    for (int k = 0; k < 6; ++k) w << c.corrections[i][k];
    w.endRow();
  }
  w.close();
}

}  // namespace

void addClosedLoopFlags(CLI::App& sub, ClosedLoopRequest* request) {
  // Each flag needs --closed-loop (without it the open-loop estimate ignored it) and refuses
  // a value the run would have replaced by the default (a negative or NaN gain or tolerance).
  CLI::Option* closed = sub.add_flag(
      "--closed-loop", request->enabled,
      "with --scenario: run the plant with hexapose's strut corrections in its servo cycle beside the open "
      "loop, and print rows tcp_uncorrected / tcp_corrected (true TCP against the commanded TCP)");
  sub.add_option("--plots", request->plots,
                 "with --closed-loop: folder for PNG figures of the commanded, uncorrected and corrected TCP paths "
                 "and their error over time (matplotlib)")
      ->needs(closed);
  sub.add_option("--integral-gain", request->integral_gain,
                 "with --closed-loop: integral gain of the correction law [1/s] (time constant 1 / gain)")
      ->check(finiteBound(0.0, false, "a gain [1/s]"))  // 0: no integral action
      ->needs(closed);
  sub.add_option("--damping-gain", request->damping_gain,
                 "with --closed-loop: active damping gain of the correction law [s] (0 = off)")
      ->check(finiteBound(0.0, false, "a gain [s]"))
      ->needs(closed);
  sub.add_option("--compliance-tolerance", request->compliance_tolerance,
                 "with --closed-loop --machine: relative compliance error the static sag correction is made robust "
                 "to (0 = trust the file, 0.3 = issue 10's +-30 %; default: the file's 3 sigma)")
      ->check(finiteRange(0.0, false, 1.0, "a relative tolerance"))  // below 1: CorrectionLawOptions::isValid
      ->needs(closed)
      ->needs("--machine");  // the static sag correction it tunes is on only with a machine file
}

int runClosedLoopEstimate(const ClosedLoopRequest& q) {
  if (q.scenario.empty()) throw io::InputError("--closed-loop needs --scenario (a simulated hexapod scenario)");
  io::ScenarioConfig config = io::loadScenario(q.scenario);
  if (!config.hexapod) {
    throw io::InputError(q.scenario + ": key 'kind': --closed-loop needs a hexapod scenario (kind: hexapod)");
  }
  if (!q.sensor.empty()) io::replaceSensor(&config, q.sensor);
  const sim::HexapodScenario& scenario = *config.hexapod;
  const std::string& sensor_path = config.sensor_path;
  experiments::ClosedLoopOptions options;
  if (!q.machine.empty()) {
    options.machine = io::loadMachine(q.machine);
    // An identified compliance also corrects a mis-configured sag feed-forward.
    options.law.static_sag_correction = true;
  }
  if (q.integral_gain >= 0.0) options.law.integral_gain = q.integral_gain;
  if (q.damping_gain >= 0.0) options.law.damping_gain = q.damping_gain;
  if (q.compliance_tolerance >= 0.0) options.law.compliance_tolerance = q.compliance_tolerance;
  const uint64_t seed = q.seed >= 0 ? static_cast<uint64_t>(q.seed) : config.seed;

  const experiments::ClosedLoopResult r = experiments::runClosedLoop(scenario, seed, options);
  switch (r.status) {
    case experiments::ClosedLoopStatus::Ok:
      break;
    case experiments::ClosedLoopStatus::InvalidInput:
    case experiments::ClosedLoopStatus::NoPlatformModel:
    case experiments::ClosedLoopStatus::MarginsRefused:
      throw io::InputError((q.machine.empty() ? q.scenario : q.machine) + ": " + r.message);
    default:
      std::fprintf(stderr, "hexapose estimate --closed-loop: %s\n", r.message.c_str());
      return 1;
  }
  std::printf("hexapose estimate --closed-loop: scenario %s (simulated), IMU %s, seed %llu; %zu cycles at %.0f Hz\n",
              config.name.c_str(), sensor_path.c_str(), static_cast<unsigned long long>(seed), r.closed_loop.t.size(),
              scenario.sample_rate_hz);
  char static_sag[64] = "off";
  if (options.law.static_sag_correction) {
    std::snprintf(static_sag, sizeof static_sag, "on (compliance tolerance %.3g)", r.compliance_tolerance);
  }
  std::printf(
      "controller model: %s; correction law: feed-forward %s, static sag %s, integral %.3g 1/s (dead band %.3g um), "
      "damping %.3g s\n",
      r.machine.source.c_str(), options.law.feed_forward ? "on" : "off", static_sag, options.law.integral_gain,
      options.law.integral_deadband * 1e6, options.law.damping_gain);
  std::printf(
      "loop margins (linearised, every structural mode): gain %.1f dB at %.1f Hz, phase %.1f deg at %.2f Hz\n\n",
      r.margins.gain_margin_db, r.margins.gain_margin_hz, r.margins.phase_margin_deg, r.margins.phase_margin_hz);
  printTable(r.table);
  std::printf("\ncorrector statuses:");
  for (const fusion::CorrectorStatus s : enumValues<fusion::CorrectorStatus>()) {
    if (r.corrector_status_counts[s] > 0) std::printf(" %s %d", toString(s), r.corrector_status_counts[s]);
  }
  std::printf("; correction law statuses:");
  for (const fusion::CorrectionStatus s : enumValues<fusion::CorrectionStatus>()) {
    if (r.law_status_counts[s] > 0) std::printf(" %s %d", toString(s), r.law_status_counts[s]);
  }
  double max_correction = 0.0;
  for (const auto& c : r.closed_loop.corrections) max_correction = std::max(max_correction, c.cwiseAbs().maxCoeff());
  std::printf(
      "\nlargest strut correction applied: %.2f um; simulation speed: open loop %.1fx, closed loop %.1fx real "
      "time (CPU time; wall clock %.1fx, %.1fx)\n",
      max_correction * 1e6, r.open_loop_speed_cpu, r.closed_loop_speed_cpu, r.open_loop_speed, r.closed_loop_speed);

  const Vec3 p_p_tcp = scenario.geometry.p_p_tcp;
  if (!q.out.empty()) {
    makeOutputDir(q.out);
    writeCsv((fs::path(q.out) / "closed_loop.csv").string(), r, p_p_tcp);
    std::printf("wrote %s/closed_loop.csv\n", q.out.c_str());
  }
  if (!q.json.empty()) {
    writeJson(q.json, config.name, seed, r);
    std::printf("wrote %s\n", q.json.c_str());
  }
  if (!q.plots.empty()) {
    makeOutputDir(q.plots);
    writeCsv((fs::path(q.plots) / "closed_loop.csv").string(), r, p_p_tcp);
    if (!runPlotScript("hexapose estimate --closed-loop", "closed_loop_plots.py", q.plots)) return 1;
    std::printf("figures in %s\n", q.plots.c_str());
  }
  return 0;
}

}  // namespace hexapose::apps
