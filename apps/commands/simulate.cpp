// hexapose simulate: run a scenario (config/scenarios/*.yaml) and write its CSV files.
//   DIR/scenario.yaml, DIR/sensor.yaml, [DIR/geometry.yaml, DIR/plant.yaml]   copies of what made the data
//   DIR/zero-input.csv                                       the static record from power-on
//   DIR/run-01/ ... DIR/run-NN/                              one folder per run
// Strut test bed runs: accel.csv (t,a,volts), motion-truth.csv (t,a,v,x), encoder.csv (t,x),
// commanded.csv (t,x). Hexapod runs: truth.csv, tcp.csv (t,x,y,z,qw,qx,qy,qz), commanded.csv,
// encoders.csv (t,l1..l6), imu.csv (t,ax,ay,az,wx,wy,wz); with --all-files also lengths.csv (true
// strut lengths) and imu-exact.csv (the error-free IMU input).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <optional>

#include "common.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string scenario;
  std::string out;
  std::optional<int> runs;
  std::optional<long long> seed;
  bool all_files = false;
};

std::vector<std::string> header(const io::ScenarioConfig& c, int run, uint64_t seed, double t_on) {
  return {"hexapose simulate: scenario " + c.name + " (" + c.path + "), run " + std::to_string(run + 1) + ", seed " +
              std::to_string(seed),
          "time since sensor power-on at t = 0: " + std::to_string(t_on) + " s; SI units (s, m, m/s^2, rad/s, V)"};
}

void writePoses(const std::string& path, const std::vector<double>& t, const std::vector<Pose>& poses,
                const std::vector<std::string>& comments) {
  io::CsvWriter w(path, {"t", "x", "y", "z", "qw", "qx", "qy", "qz"}, comments);
  for (size_t i = 0; i < t.size(); ++i) {
    const Eigen::Quaterniond q = poses[i].quaternion();
    w << t[i] << poses[i].p.x() << poses[i].p.y() << poses[i].p.z() << q.w() << q.x() << q.y() << q.z();
    w.endRow();
  }
  w.close();
}

void writeLengths(const std::string& path, const std::vector<double>& t, const std::vector<StrutLengths>& l,
                  const std::vector<std::string>& comments) {
  io::CsvWriter w(path, {"t", "l1", "l2", "l3", "l4", "l5", "l6"}, comments);
  for (size_t i = 0; i < t.size(); ++i) {
    w << t[i];
    for (int k = 0; k < 6; ++k) w << l[i][k];
    w.endRow();
  }
  w.close();
}

void writeImu(const std::string& path, const std::vector<imu::ImuSample>& samples,
              const std::vector<std::string>& comments) {
  io::CsvWriter w(path, {"t", "ax", "ay", "az", "wx", "wy", "wz"}, comments);
  for (const auto& s : samples) {
    w << s.t << s.f_i.x() << s.f_i.y() << s.f_i.z() << s.w_i.x() << s.w_i.y() << s.w_i.z();
    w.endRow();
  }
  w.close();
}

void writeSeries(const std::string& path, const std::vector<std::string>& columns,
                 const std::vector<const std::vector<double>*>& data, const std::vector<std::string>& comments) {
  io::CsvWriter w(path, columns, comments);
  for (size_t i = 0; i < data[0]->size(); ++i) {
    for (const auto* d : data) w << (*d)[i];
    w.endRow();
  }
  w.close();
}

// t, a and, for a voltage sensor, volts.
void writeAccel(const std::string& path, const std::vector<double>& t, const std::vector<double>& a,
                const std::vector<double>& volts, const std::vector<std::string>& comments) {
  if (volts.empty()) return writeSeries(path, {"t", "a"}, {&t, &a}, comments);
  writeSeries(path, {"t", "a", "volts"}, {&t, &a, &volts}, comments);
}

double writeStrutRun(const io::ScenarioConfig& c, const fs::path& dir, uint64_t seed, int run) {
  const sim::StrutRunResult r = sim::runStrutTestBed(*c.strut_bed, seed, run);
  if (!r.summary.ok()) throw std::runtime_error("run " + std::to_string(run + 1) + ": " + r.summary.message);
  const auto comments = header(c, run, seed, r.time_since_power_on);
  writeAccel((dir / "accel.csv").string(), r.t, r.accel, r.volts, comments);
  writeSeries((dir / "motion-truth.csv").string(), {"t", "a", "v", "x"}, {&r.t, &r.a, &r.v, &r.x}, comments);
  writeSeries((dir / "encoder.csv").string(), {"t", "x"}, {&r.t, &r.encoder}, comments);
  writeSeries((dir / "commanded.csv").string(), {"t", "x"}, {&r.t, &r.commanded}, comments);
  return r.t.empty() ? 0.0 : r.t.back();
}

double writeHexapodRun(const io::ScenarioConfig& c, const fs::path& dir, uint64_t seed, int run, bool all_files) {
  const sim::HexapodRunResult r = sim::runHexapod(*c.hexapod, seed, run);
  if (!r.summary.ok()) throw std::runtime_error("run " + std::to_string(run + 1) + ": " + r.summary.message);
  const auto comments = header(c, run, seed, r.time_since_power_on);
  writePoses((dir / "truth.csv").string(), r.t, r.T_b_p, comments);
  writePoses((dir / "tcp.csv").string(), r.t, r.T_b_tcp, comments);
  writeLengths((dir / "commanded.csv").string(), r.t, r.commanded, comments);
  writeLengths((dir / "encoders.csv").string(), r.t, r.encoders, comments);
  writeImu((dir / "imu.csv").string(), r.imu, comments);
  if (all_files) {
    writeLengths((dir / "lengths.csv").string(), r.t, r.lengths, comments);
    writeImu((dir / "imu-exact.csv").string(), r.imu_exact, comments);
  }
  return r.t.empty() ? 0.0 : r.t.back();
}

void writeZeroInput(const io::ScenarioConfig& c, const fs::path& dir, uint64_t seed) {
  const uint64_t zseed = sim::runSeed(seed, -1);
  const std::vector<std::string> comments = {"hexapose simulate: zero-input (static) record of scenario " + c.name +
                                             " from sensor power-on, seed " + std::to_string(seed) +
                                             "; one sample per 1/rate s (logger means, no band limit)"};
  if (c.strut_bed) {
    const auto& s = *c.strut_bed;
    const sim::ZeroInputRecord z = sim::simulateZeroInput(s.accelerometer, imu::Vec3(0, 0, s.gravity),
                                                          s.zero_input_duration, s.zero_input_rate_hz, zseed);
    std::vector<double> a(z.t.size());
    for (size_t i = 0; i < a.size(); ++i) a[i] = z.value[i].x();
    writeAccel((dir / "zero-input.csv").string(), z.t, a, z.volts, comments);
  } else {
    writeImu((dir / "zero-input.csv").string(), sim::simulateHexapodZeroInput(*c.hexapod, zseed), comments);
  }
}

int runSimulate(const SimulateOptions& o) {
  const io::ScenarioConfig c = io::loadScenario(o.scenario);
  const int runs = o.runs.value_or(c.runs);
  if (runs < 1 || runs > 10000) throw io::InputError("--runs: expected 1..10000, got " + std::to_string(runs));
  if (o.seed && *o.seed < 0) throw io::InputError("--seed: expected a seed >= 0");
  const uint64_t seed = o.seed ? static_cast<uint64_t>(*o.seed) : c.seed;
  const fs::path dir = makeOutputDir(o.out);
  std::error_code ec;
  const std::pair<std::string, const char*> copies[] = {{c.path, "scenario.yaml"},
                                                        {c.sensor_path, "sensor.yaml"},
                                                        {c.geometry_path, "geometry.yaml"},
                                                        {c.plant_path, "plant.yaml"}};
  for (const auto& [from, to] : copies) {
    if (!from.empty() && !fs::copy_file(from, dir / to, fs::copy_options::overwrite_existing, ec) && ec)
      throw io::InputError(o.out + ": cannot copy the scenario files: " + ec.message());
  }

  const bool tty = isatty(fileno(stderr)) != 0;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  writeZeroInput(c, dir, seed);
  double simulated = 0.0;
  for (int run = 0; run < runs; ++run) {
    const fs::path run_dir = makeOutputDir((dir / ((run < 9 ? "run-0" : "run-") + std::to_string(run + 1))).string());
    simulated +=
        c.strut_bed ? writeStrutRun(c, run_dir, seed, run) : writeHexapodRun(c, run_dir, seed, run, o.all_files);
    if (tty) {
      const int width = 30, done = (run + 1) * width / runs;
      std::fprintf(stderr, "\r[%.*s%*s] %d/%d runs", done, "==============================", width - done, "", run + 1,
                   runs);
      std::fflush(stderr);
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  // Both figures include the zero-input record and all CSV writing (not the config loading).
  std::printf(
      "hexapose simulate: %s, %d run%s, %.1f s simulated in %.2f s wall / %.2f s CPU (%.0fx / %.0fx real time) -> "
      "%s\n",
      c.name.c_str(), runs, runs == 1 ? "" : "s", simulated, wall, cpu, wall > 0 ? simulated / wall : 0.0,
      cpu > 0 ? simulated / cpu : 0.0, o.out.c_str());
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<SimulateOptions>();
  sub.add_option("--scenario", o->scenario, "scenario YAML, e.g. config/scenarios/strut-100mm.yaml")->required();
  sub.add_option("--out", o->out, "output folder (created): DIR/run-01/..., DIR/zero-input.csv")->required();
  sub.add_option("--runs", o->runs, "number of runs (default: the scenario's `runs`)");
  sub.add_option("--seed", o->seed, "random seed (default: the scenario's `seed`)");
  sub.add_flag("--all-files", o->all_files,
               "hexapod: also write lengths.csv (true strut lengths) and imu-exact.csv (error-free IMU)");
  return [o] { return runSimulate(*o); };
}

const bool registered = registerSubcommand(
    {"simulate", "Simulate a scenario (strut test bed or hexapod): truth, encoders, IMU/accelerometer CSV files",
     setup});

}  // namespace
}  // namespace hexapose::apps
