// Latency tails of the 1 kHz path (issue 14): every call of fusion::PoseCorrector::step and
// of forwardKinematics is timed on its own (steady_clock) over a long record, and the
// median, p99, p99.9 and max per-call time are printed with the machine's load
// (/proc/loadavg) at the start and the end, since a tail measured on a busy machine is the
// machine's tail as much as the code's.
//   build/release/tests/latency_benchmark [--cycles N] [--json FILE]
// The record: the analytic trajectory of tests/common (1 Hz, 50 mm, 0.1 rad) at 1 kHz with
// exact IMU samples and strut lengths through IK plus white noise (the filter's own IMU
// densities, 1 um on the encoders), 20 000 cycles replayed; the corrector is reset between
// replays outside the timing. FK is seeded by the previous cycle's solution, as `hexapose
// fk` does. CI runs it with --benchmark_min_time=... (the brief run of every benchmark),
// which here means 20 000 cycles.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "analytic_trajectory.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace {
using namespace hexapose;
using Clock = std::chrono::steady_clock;

struct Record {
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> lengths;
  std::vector<Pose> commanded;
};

Record makeRecord(const Geometry& g, const fusion::CorrectorOptions& options, int n) {
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m, g.R_level_b, g.site.gravity);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  const double dt = 1e-3;
  std::mt19937_64 rng(14);
  std::normal_distribution<double> normal(0.0, 1.0);
  Record r;
  for (int k = 0; k < n; ++k) {
    const double t = 0.25 + k * dt;  // a turning point: reset() starts at rest
    imu::ImuSample s = imu::exactImuSample(t, traj.motion(t), mount, g_b);
    for (int a = 0; a < 3; ++a) {
      s.f_i[a] += options.ekf.accel_noise_density / std::sqrt(dt) * normal(rng);
      s.w_i[a] += options.ekf.gyro_noise_density / std::sqrt(dt) * normal(rng);
    }
    StrutLengths l = inverseKinematics(g, traj.pose(t));
    for (int j = 0; j < 6; ++j) l[j] += 1e-6 * normal(rng);
    r.imu.push_back(s);
    r.lengths.push_back(l);
    r.commanded.push_back(traj.pose(t));
  }
  return r;
}

struct Tail {
  double median = 0, p99 = 0, p999 = 0, max = 0, mean = 0;  ///< [s]
};

Tail tailOf(std::vector<double> d) {
  std::sort(d.begin(), d.end());
  auto at = [&](double q) { return d[std::min(d.size() - 1, static_cast<size_t>(q * static_cast<double>(d.size())))]; };
  Tail t;
  t.median = at(0.5);
  t.p99 = at(0.99);
  t.p999 = at(0.999);
  t.max = d.back();
  double sum = 0;
  for (double x : d) sum += x;
  t.mean = sum / static_cast<double>(d.size());
  return t;
}

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  f >> a >> b >> c;
  return a + " " + b + " " + c;
}

void printRow(const char* name, const Tail& t) {
  std::printf("| %-30s | %8.2f | %8.2f | %8.2f | %8.2f | %8.2f | %13.2f |\n", name, t.median * 1e6, t.p99 * 1e6,
              t.p999 * 1e6, t.max * 1e6, t.mean * 1e6, t.p999 / t.median);
}

void jsonTail(std::FILE* f, const char* name, const Tail& t, bool last) {
  std::fprintf(
      f,
      "  \"%s\": {\"median_us\": %.4f, \"p99_us\": %.4f, \"p99_9_us\": %.4f, \"max_us\": %.4f, \"mean_us\": %.4f, "
      "\"p99_9_over_median\": %.4f}%s\n",
      name, t.median * 1e6, t.p99 * 1e6, t.p999 * 1e6, t.max * 1e6, t.mean * 1e6, t.p999 / t.median, last ? "" : ",");
}

}  // namespace

int main(int argc, char** argv) {
  long cycles = 200000;
  std::string json;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cycles" && i + 1 < argc) {
      cycles = std::atol(argv[++i]);
    } else if (a == "--json" && i + 1 < argc) {
      json = argv[++i];
    } else if (a.rfind("--benchmark_min_time", 0) == 0) {
      cycles = 20000;  // the brief CI run of every benchmark
    } else {
      std::fprintf(
          stderr,
          "latency_benchmark: unknown argument '%s'\nusage: latency_benchmark [--cycles N >= 1000] [--json FILE]\n",
          a.c_str());
      return 2;
    }
  }
  if (cycles < 1000) {
    std::fprintf(stderr, "latency_benchmark: --cycles must be >= 1000, got %ld\n", cycles);
    return 2;
  }

  const Geometry g = defaultMachineToolGeometry();
  const fusion::CorrectorOptions options;
  const int n = 20000;
  const Record rec = makeRecord(g, options, n);
  const std::string load_before = loadAverage();

  std::vector<double> step_time(static_cast<size_t>(cycles)), fk_time(static_cast<size_t>(cycles));
  std::array<long, fusion::kCorrectorStatusCount> statuses{};
  long fk_not_converged = 0;
  {
    fusion::PoseCorrector corrector(g, options);
    fusion::CorrectorOutput out;
    int k = n;
    for (long c = 0; c < cycles; ++c) {
      if (k == n) {  // replay (untimed)
        corrector.reset(rec.imu[0], rec.lengths[0], g.T_b_p_home);
        k = 1;
      }
      const auto t0 = Clock::now();
      const fusion::CorrectorStatus s = corrector.step(rec.imu[k], rec.lengths[k], rec.commanded[k], &out);
      const auto t1 = Clock::now();
      step_time[static_cast<size_t>(c)] = std::chrono::duration<double>(t1 - t0).count();
      ++statuses[static_cast<size_t>(s)];
      ++k;
    }
  }
  {
    Pose T = g.T_b_p_home;
    int k = 0;
    for (long c = 0; c < cycles; ++c) {
      if (k == n) k = 0, T = g.T_b_p_home;
      Pose T_next;
      const auto t0 = Clock::now();
      const FkSummary s = forwardKinematics(g, rec.lengths[k], T, &T_next);
      const auto t1 = Clock::now();
      fk_time[static_cast<size_t>(c)] = std::chrono::duration<double>(t1 - t0).count();
      if (!s.converged()) ++fk_not_converged;
      T = T_next;
      ++k;
    }
  }
  const std::string load_after = loadAverage();
  const Tail step = tailOf(step_time), fk = tailOf(fk_time);

  std::printf("latency_benchmark: %ld cycles each (a %d-cycle 1 kHz record replayed), %u hardware threads\n", cycles, n,
              std::thread::hardware_concurrency());
  std::printf("load average (1, 5, 15 min): %s before, %s after\n\n", load_before.c_str(), load_after.c_str());
  std::printf("| %-30s | %8s | %8s | %8s | %8s | %8s | %13s |\n", "per call [us]", "median", "p99", "p99.9", "max",
              "mean", "p99.9/median");
  std::printf("|%s|----------|----------|----------|----------|----------|---------------|\n",
              std::string(32, '-').c_str());
  printRow("PoseCorrector::step", step);
  printRow("forwardKinematics (seeded)", fk);
  std::printf("\nstep statuses:");
  for (int s = 0; s < fusion::kCorrectorStatusCount; ++s)
    if (statuses[s] > 0) std::printf(" %s %ld", toString(static_cast<fusion::CorrectorStatus>(s)), statuses[s]);
  std::printf("; FK not converged: %ld\n", fk_not_converged);

  if (!json.empty()) {
    std::FILE* f = std::fopen(json.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "latency_benchmark: %s: cannot write: %s\n", json.c_str(), std::strerror(errno));
      return 2;
    }
    std::fprintf(f, "{\n  \"cycles\": %ld,\n  \"loadavg_before\": \"%s\",\n  \"loadavg_after\": \"%s\",\n", cycles,
                 load_before.c_str(), load_after.c_str());
    std::fprintf(f, "  \"hardware_threads\": %u,\n", std::thread::hardware_concurrency());
    jsonTail(f, "corrector_step", step, false);
    jsonTail(f, "forward_kinematics", fk, true);
    std::fprintf(f, "}\n");
    std::fclose(f);
  }
  return 0;
}
