// Simulation speed: simulated seconds per wall-clock second of the two shipped scenarios'
// plants (the library part of `hexapose simulate`; the command prints the figure with CSV
// writing included). Counter "realtime_x" = simulated time / wall time.
#include <benchmark/benchmark.h>

#include <cmath>

#include "hexapose/imu/allan.hpp"
#include "hexapose/imu/sensor_model.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "hexapose/sim/strut_bed.hpp"

namespace {
using namespace hexapose;

sim::HexapodScenario hexapod100mm() {
  sim::HexapodScenario s;
  sim::TcpMove move;
  move.position = s.geometry.T_b_p_home.act(s.geometry.p_p_tcp) + Vec3(0.1, 0.0, 0.0);
  move.profile = {sim::ProfileShape::JerkLimited, 1.0, 0.25, 3.0, 60.0};
  move.dwell = 1.5;
  s.moves.push_back(move);
  s.imu.accelerometer.axis.fill({.white_density = 60e-6 * 9.80665});
  s.imu.gyroscope.axis.fill({.white_density = 4.4e-5});
  return s;
}

// Args: method (0 BDF, 1 Adams), -log10 of the relative tolerance (absolute = rtol / 100).
void BM_HexapodPlant(benchmark::State& state) {
  sim::HexapodScenario s = hexapod100mm();
  s.integrator.method = state.range(0) == 0 ? sim::IntegratorMethod::Bdf : sim::IntegratorMethod::Adams;
  s.integrator.relative_tolerance = std::pow(10.0, -static_cast<double>(state.range(1)));
  s.integrator.absolute_tolerance = s.integrator.relative_tolerance / 100.0;
  const double simulated = s.duration();
  long steps = 0, rhs = 0;
  for (auto _ : state) {
    const sim::HexapodRunResult r = sim::runHexapod(s, 1, 0);
    steps = r.summary.integrator_steps;
    rhs = r.summary.rhs_evaluations;
    benchmark::DoNotOptimize(r.T_b_p.back());
  }
  state.counters["realtime_x"] =
      benchmark::Counter(simulated * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cvode_steps"] = static_cast<double>(steps);
  state.counters["rhs_evals"] = static_cast<double>(rhs);
}
BENCHMARK(BM_HexapodPlant)
    ->Args({0, 8})
    ->Args({1, 8})
    ->Args({0, 7})
    ->Args({1, 7})
    ->Args({0, 6})
    ->Unit(benchmark::kMillisecond);

void BM_StrutTestBed(benchmark::State& state) {
  sim::StrutBedScenario s;
  s.vibration = {{160.0, 0.5}, {270.0, 0.3}};
  s.profile = {sim::ProfileShape::JerkLimited, 1.0, 0.4, 10.0, 250.0};
  const double simulated = s.duration();
  for (auto _ : state) {
    const sim::StrutRunResult r = sim::runStrutTestBed(s, 1, 0);
    benchmark::DoNotOptimize(r.x.back());
  }
  state.counters["realtime_x"] =
      benchmark::Counter(simulated * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_StrutTestBed)->Unit(benchmark::kMillisecond);

void BM_AllanOneAxis(benchmark::State& state) {
  imu::SensorModel m = imu::idealSensor(1);
  m.axis[0].white_density = 1e-3;
  imu::Sensor sensor(m, 100.0, 1);
  std::vector<double> x(static_cast<size_t>(state.range(0)));
  for (size_t i = 0; i < x.size(); ++i) x[i] = sensor.sample(0.01 * i, imu::Vec3::Zero()).x();
  for (auto _ : state) benchmark::DoNotOptimize(imu::allanDeviation(x, 0.01).size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_AllanOneAxis)->Arg(1 << 20)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
