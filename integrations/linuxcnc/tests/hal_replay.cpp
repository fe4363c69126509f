// SPDX-License-Identifier: GPL-2.0-or-later
// The other half of the halrun test of hexapose_corrector (halrun_corrector_test.sh):
//   hal_replay stream IMU.csv ENCODERS.csv COMMANDED.csv GEOMETRY.yaml LENGTH_SCALE ANGLE_SCALE ROWS OUT.txt
//     writes the streamer input (one row per 1 kHz cycle: joint.0-5.fb, imu.ax-wz, cmd.x-c, in
//     the component's units, %.17g) from a simulate record; commanded strut lengths become
//     commanded poses by FK (each row seeded by the previous), as a controller knows them.
//   hal_replay compare STREAM.txt SAMPLED.txt GEOMETRY.yaml SENSOR.yaml|- RATE_HZ LENGTH_SCALE ANGLE_SCALE PERIOD_NS
//              [BAND_LIMIT_INVERSE (0|1, the component's band_limit_inverse=; default 0)]
//     runs the same C API calls the component makes on each stream row (reset on the first
//     cycle, then step, t = cycle * period) and compares them with what halsampler captured:
//     corrections and fused pose within 1e-9 m / 1e-9 rad, status and FK iterations equal,
//     sample for sample. Prints the thread function time (the .time pin, TSC clocks) p50/p99/max
//     in microseconds. Exit code 0 when every sample matches.
//   hal_replay compare-estimate SAMPLED.txt ESTIMATE.csv LENGTH_SCALE ANGLE_SCALE
//     compares the same capture with `hexapose estimate`'s estimate.csv on the same record
//     (its row k is cycle k + 1: estimate reports the steps after the reset): fused pose within
//     1e-9 m and 1e-9 rad, corrections within 1e-9 m, status names and FK iterations equal.
#include <x86intrin.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hexapose/c_api.h"
#include "hexapose_rtapi_common.h"

namespace {

[[noreturn]] void die(const std::string& message) {
  std::fprintf(stderr, "hal_replay: %s\n", message.c_str());
  std::exit(2);
}

/// A CSV file (docs/formats.md): '#' comments, one header naming the columns, found by name.
struct Csv {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<double>> rows;
  const std::vector<double>& row(std::size_t i) const { return rows.at(i); }
  bool has(const std::string& name) const { return column.count(name) > 0; }
  std::size_t at(const std::string& name, const std::string& path) const {
    const auto it = column.find(name);
    if (it == column.end()) die(path + ": no column '" + name + "'");
    return it->second;
  }
};

Csv readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) die(path + ": cannot open");
  Csv csv;
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    if (!header) {
      for (std::size_t i = 0; std::getline(ss, cell, ','); ++i) {
        cell.erase(0, cell.find_first_not_of(" \t"));
        cell.erase(cell.find_last_not_of(" \t\r") + 1);
        csv.column[cell] = i;
      }
      header = true;
      continue;
    }
    std::vector<double> values;
    while (std::getline(ss, cell, ',')) values.push_back(std::strtod(cell.c_str(), nullptr));
    csv.rows.push_back(values);
  }
  return csv;
}

std::vector<std::vector<double>> readTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) die(path + ": cannot open");
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> values;
    double v;
    while (ss >> v) values.push_back(v);
    if (!values.empty()) rows.push_back(values);
  }
  return rows;
}

hexapose_geometry* loadGeometry(const char* path) {
  hexapose_geometry* g = nullptr;
  if (hexapose_geometry_load(path, &g) != HEXAPOSE_OK) die(hexapose_last_error_message());
  return g;
}

int stream(char** argv) {
  const Csv imu = readCsv(argv[2]), enc = readCsv(argv[3]), cmd = readCsv(argv[4]);
  hexapose_geometry* g = loadGeometry(argv[5]);
  const double ls = std::atof(argv[6]), as = std::atof(argv[7]);
  const std::size_t rows =
      std::min({imu.rows.size(), enc.rows.size(), cmd.rows.size(), static_cast<std::size_t>(std::atol(argv[8]))});
  FILE* out = std::fopen(argv[9], "w");
  if (out == nullptr) die(std::string(argv[9]) + ": cannot write");
  const char* imu_cols[6] = {"ax", "ay", "az", "wx", "wy", "wz"};
  double seed[7];
  hexapose_geometry_home(g, seed, nullptr, nullptr);
  const bool cmd_is_pose = cmd.has("qw");
  for (std::size_t i = 0; i < rows; ++i) {
    if (std::abs(imu.row(i)[imu.at("t", argv[2])] - enc.row(i)[enc.at("t", argv[3])]) > 1e-9 ||
        std::abs(imu.row(i)[imu.at("t", argv[2])] - cmd.row(i)[cmd.at("t", argv[4])]) > 1e-9) {
      die("row " + std::to_string(i + 1) + ": the IMU, encoder and commanded files do not share their time column");
    }
    double pose[7], world[6];
    if (cmd_is_pose) {
      const char* names[7] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
      for (int k = 0; k < 7; ++k) pose[k] = cmd.row(i)[cmd.at(names[k], argv[4])];
    } else {
      double l[6];
      for (int k = 0; k < 6; ++k) l[k] = cmd.row(i)[cmd.at("l" + std::to_string(k + 1), argv[4])];
      hexapose_fk_summary s;
      hexapose_fk(g, l, seed, nullptr, pose, &s);
      if (s.status != HEXAPOSE_FK_CONVERGED)
        die(std::string(argv[4]) + ": row " + std::to_string(i + 1) + ": FK failed");
      std::copy(pose, pose + 7, seed);
    }
    hexapose_pose_to_world(pose, ls, as, world);
    for (int k = 0; k < 6; ++k)
      std::fprintf(out, "%.17g ", enc.row(i)[enc.at("l" + std::to_string(k + 1), argv[3])] * ls);
    for (int k = 0; k < 6; ++k) std::fprintf(out, "%.17g ", imu.row(i)[imu.at(imu_cols[k], argv[2])]);
    for (int k = 0; k < 6; ++k) std::fprintf(out, "%.17g%s", world[k], k == 5 ? "\n" : " ");
  }
  std::fclose(out);
  hexapose_geometry_free(g);
  std::printf("hal_replay: %zu rows to %s\n", rows, argv[9]);
  return 0;
}

/// TSC ticks per second, against CLOCK_MONOTONIC over 200 ms (rtapi_get_clocks is rdtsc).
double tscHz() {
  timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  const unsigned long long t0 = __rdtsc();
  do {
    clock_gettime(CLOCK_MONOTONIC, &b);
  } while ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec) < 2e8);
  const unsigned long long t1 = __rdtsc();
  return static_cast<double>(t1 - t0) / ((b.tv_sec - a.tv_sec) + (b.tv_nsec - a.tv_nsec) * 1e-9);
}

int compare(int argc, char** argv) {
  const auto in = readTable(argv[2]), sampled = readTable(argv[3]);
  hexapose_geometry* g = loadGeometry(argv[4]);
  const std::string sensor = argv[5];
  const double rate = std::atof(argv[6]), ls = std::atof(argv[7]), as = std::atof(argv[8]);
  const long period = std::atol(argv[9]);
  hexapose_corrector_options options;
  hexapose_corrector_options_default(&options);
  if (sensor != "-" && hexapose_corrector_options_from_sensor(sensor.c_str(), rate, &options) != HEXAPOSE_OK) {
    die(hexapose_last_error_message());
  }
  options.band_limit_inverse = argc > 10 ? std::atoi(argv[10]) : 0;
  hexapose_corrector* c = nullptr;
  if (hexapose_corrector_create(g, &options, &c) != HEXAPOSE_OK) die(hexapose_last_error_message());
  if (sampled.size() < in.size()) {
    die("sampler captured " + std::to_string(sampled.size()) + " rows of " + std::to_string(in.size()));
  }
  double max_corr = 0.0, max_pos = 0.0, max_rot = 0.0, max_corr_seen = 0.0;
  long status_mismatch = 0, iteration_mismatch = 0, ok = 0;
  std::vector<double> times_us;
  const double hz = tscHz();
  bool initialised = false;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const auto& r = in[i];
    const auto& s = sampled[i];
    if (r.size() != 18 || s.size() < 15) die("row " + std::to_string(i + 1) + ": wrong column count");
    // exactly the component's update(): same inputs, same conversions, same calls
    hexapose_imu_sample imu;
    imu.t = static_cast<double>(i) * (static_cast<double>(period) * 1e-9);
    for (int k = 0; k < 3; ++k) {
      imu.f[k] = r[6 + k];
      imu.w[k] = r[9 + k];
    }
    double lengths[6], commanded[7], world[6], corrections[6] = {0};
    for (int k = 0; k < 6; ++k) lengths[k] = r[k] / ls;
    hexapose_world_to_pose(r[12], r[13], r[14], r[15], r[16], r[17], ls, as, commanded);
    int status, iterations = 0;
    if (!initialised) {
      status = hexapose_corrector_reset(c, &imu, lengths, commanded);
      initialised = status == HEXAPOSE_CORRECTOR_OK;
      for (int k = 0; k < 6; ++k) world[k] = r[12 + k];
    } else {
      hexapose_corrector_output out;
      status = hexapose_corrector_step(c, &imu, lengths, commanded, &out);
      iterations = out.fk.iterations;
      for (int k = 0; k < 6; ++k) corrections[k] = out.corrections[k];
      hexapose_pose_to_world(out.pose_fused, ls, as, world);
    }
    ok += status == HEXAPOSE_CORRECTOR_OK ? 1 : 0;
    for (int k = 0; k < 6; ++k) {
      max_corr = std::max(max_corr, std::abs(s[k] / ls - corrections[k]));
      max_corr_seen = std::max(max_corr_seen, std::abs(corrections[k]));
    }
    for (int k = 0; k < 3; ++k) {
      max_pos = std::max(max_pos, std::abs(s[6 + k] - world[k]) / ls);
      max_rot = std::max(max_rot, std::abs(s[9 + k] - world[3 + k]) / as);
    }
    status_mismatch += static_cast<int>(s[12]) != status ? 1 : 0;
    iteration_mismatch += static_cast<int>(s[13]) != iterations ? 1 : 0;
    if (i > 0) times_us.push_back(s[14] / hz * 1e6);
  }
  std::sort(times_us.begin(), times_us.end());
  const auto pct = [&](double p) { return times_us[static_cast<std::size_t>(p * (times_us.size() - 1))]; };
  std::printf("hal_replay: %zu samples, hexapose_corrector in halrun vs the C API replay of the same record:\n",
              in.size());
  std::printf("  corrections max diff %.3g m (largest correction %.3g m), fused position %.3g m, angles %.3g rad\n",
              max_corr, max_corr_seen, max_pos, max_rot);
  std::printf("  status mismatches %ld, FK iteration mismatches %ld; corrector ok on %ld samples\n", status_mismatch,
              iteration_mismatch, ok);
  std::printf("  hexapose-corrector.update time (HAL .time pin, TSC %.4g GHz): p50 %.2f us, p99 %.2f us, max %.2f us\n",
              hz * 1e-9, pct(0.5), pct(0.99), times_us.back());
  hexapose_corrector_free(c);
  hexapose_geometry_free(g);
  const bool pass = max_corr <= 1e-9 && max_pos <= 1e-9 && max_rot <= 1e-9 && status_mismatch == 0 &&
                    iteration_mismatch == 0 && max_corr_seen > 0.0 && ok > 0;
  if (pct(0.99) > 30.0) std::printf("  p99 above the issue's 30 us target\n");
  std::printf("hal_replay: %s\n", pass ? "match" : "MISMATCH");
  return pass ? 0 : 1;
}

/// Rotation angle [rad] between two unit quaternions (w, x, y, z), from the vector part of
/// conj(qa) * qb.
double quaternionAngle(const double* qa, const double* qb) {
  const double w = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
  const double x = qa[0] * qb[1] - qa[1] * qb[0] - qa[2] * qb[3] + qa[3] * qb[2];
  const double y = qa[0] * qb[2] + qa[1] * qb[3] - qa[2] * qb[0] - qa[3] * qb[1];
  const double z = qa[0] * qb[3] - qa[1] * qb[2] + qa[2] * qb[1] - qa[3] * qb[0];
  return 2.0 * std::atan2(std::sqrt(x * x + y * y + z * z), std::abs(w));
}

/// The status column of estimate.csv is text; read it again by name.
std::vector<std::string> readColumnText(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> values;
  long index = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ',')) {
      cell.erase(0, cell.find_first_not_of(" \t"));
      cell.erase(cell.find_last_not_of(" \t\r") + 1);
      cells.push_back(cell);
    }
    if (index < 0) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i] == name) index = static_cast<long>(i);
      }
      if (index < 0) die(path + ": no column '" + name + "'");
      continue;
    }
    values.push_back(cells.at(static_cast<std::size_t>(index)));
  }
  return values;
}

int compareEstimate(char** argv) {
  const auto sampled = readTable(argv[2]);
  const Csv est = readCsv(argv[3]);
  const std::vector<std::string> est_status = readColumnText(argv[3], "status");
  const double ls = std::atof(argv[4]), as = std::atof(argv[5]);
  const std::size_t n = std::min(sampled.size() - 1, est.rows.size());
  double max_corr = 0.0, max_pos = 0.0, max_rot = 0.0;
  long status_mismatch = 0, iteration_mismatch = 0;
  const char* q_names[4] = {"qw", "qx", "qy", "qz"};
  for (std::size_t i = 0; i < n; ++i) {
    const auto& s = sampled[i + 1];
    const auto& e = est.row(i);
    double pose[7], q_est[4];
    hexapose_world_to_pose(s[6], s[7], s[8], s[9], s[10], s[11], ls, as, pose);
    for (int k = 0; k < 4; ++k) q_est[k] = e[est.at(q_names[k], argv[3])];
    max_rot = std::max(max_rot, quaternionAngle(pose + 3, q_est));
    max_pos = std::max({max_pos, std::abs(pose[0] - e[est.at("x", argv[3])]),
                        std::abs(pose[1] - e[est.at("y", argv[3])]), std::abs(pose[2] - e[est.at("z", argv[3])])});
    for (int k = 0; k < 6; ++k) {
      max_corr = std::max(max_corr, std::abs(s[k] / ls - e[est.at("dl" + std::to_string(k + 1), argv[3])]));
    }
    status_mismatch += est_status.at(i) != hexapose_corrector_status_string(static_cast<int>(s[12])) ? 1 : 0;
    iteration_mismatch += static_cast<int>(s[13]) != static_cast<int>(e[est.at("fk_iterations", argv[3])]) ? 1 : 0;
  }
  std::printf("hal_replay: %zu samples, hexapose_corrector in halrun vs hexapose estimate's estimate.csv:\n", n);
  std::printf(
      "  corrections max diff %.3g m, fused position %.3g m, rotation %.3g rad; status mismatches %ld, FK "
      "iteration mismatches %ld\n",
      max_corr, max_pos, max_rot, status_mismatch, iteration_mismatch);
  const bool pass = n > 0 && max_corr <= 1e-9 && max_pos <= 1e-9 && max_rot <= 1e-9 && status_mismatch == 0 &&
                    iteration_mismatch == 0;
  std::printf("hal_replay: %s\n", pass ? "match" : "MISMATCH");
  return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  if (command == "stream" && argc == 10) return stream(argv);
  if (command == "compare" && (argc == 10 || argc == 11)) return compare(argc, argv);
  if (command == "compare-estimate" && argc == 6) return compareEstimate(argv);
  std::fprintf(
      stderr,
      "usage: hal_replay stream IMU.csv ENCODERS.csv COMMANDED.csv GEOMETRY.yaml LENGTH_SCALE ANGLE_SCALE ROWS "
      "OUT.txt\n       hal_replay compare STREAM.txt SAMPLED.txt GEOMETRY.yaml SENSOR.yaml|- RATE_HZ "
      "LENGTH_SCALE ANGLE_SCALE PERIOD_NS [BAND_LIMIT_INVERSE]\n       hal_replay compare-estimate SAMPLED.txt "
      "ESTIMATE.csv LENGTH_SCALE "
      "ANGLE_SCALE\n");
  return 2;
}
