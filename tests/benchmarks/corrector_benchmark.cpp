// Google Benchmark of one control cycle of fusion::PoseCorrector::step (strapdown + EKF
// propagation, IMU-seeded FK, EKF update, pose error, strut corrections) on an analytic
// trajectory at 1 kHz, and of its parts.
//   build/release/tests/corrector_benchmark --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "analytic_trajectory.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace {
using namespace hexapose;

struct Inputs {
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> lengths;
  std::vector<Pose> commanded;
};

Inputs makeInputs(const Geometry& g, int n) {
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  Inputs in;
  for (int k = 0; k < n; ++k) {
    const double t = 0.25 + k * 1e-3;
    in.imu.push_back(imu::exactImuSample(t, traj.motion(t), mount, g_b));
    in.lengths.push_back(inverseKinematics(g, traj.pose(t)));
    in.commanded.push_back(traj.pose(t));
  }
  return in;
}

void CorrectorStep(benchmark::State& state) {
  const Geometry g = defaultMachineToolGeometry();
  const int n = 20000;
  const Inputs in = makeInputs(g, n);
  fusion::PoseCorrector corrector(g);
  corrector.reset(in.imu[0], in.lengths[0], g.T_b_p_home);
  fusion::CorrectorOutput out;
  int k = 1;
  long not_ok = 0;
  for (auto _ : state) {
    if (k == n) {  // start over (outside the timing)
      state.PauseTiming();
      corrector.reset(in.imu[0], in.lengths[0], g.T_b_p_home);
      k = 1;
      state.ResumeTiming();
    }
    not_ok += corrector.step(in.imu[k], in.lengths[k], in.commanded[k], &out) != fusion::CorrectorStatus::Ok;
    benchmark::DoNotOptimize(out);
    ++k;
  }
  state.counters["not_ok"] = static_cast<double>(not_ok);
}
BENCHMARK(CorrectorStep);

void EkfPropagate(benchmark::State& state) {
  const Geometry g = defaultMachineToolGeometry();
  const Inputs in = makeInputs(g, 2);
  fusion::PoseEkf ekf;
  imu::NavState x;
  x.t = in.imu[0].t;
  ekf.reset(x, in.imu[0]);
  imu::ImuSample s = in.imu[1];
  const Vec3 g_b(0, 0, -9.81);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ekf.propagate(s, g_b));
    s.t += 1e-3;
  }
}
BENCHMARK(EkfPropagate);

}  // namespace

BENCHMARK_MAIN();
