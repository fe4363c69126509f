// Throughput of the 1-D error-reduction chain: integration, FIR, the drift fit, the smoother.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "hexapose/imu/bias_model.hpp"
#include "hexapose/imu/fir.hpp"
#include "hexapose/imu/integrate.hpp"
#include "hexapose/imu/smoother.hpp"

namespace hexapose::imu {
namespace {

std::vector<double> signal(size_t n) {
  std::vector<double> a(n);
  for (size_t k = 0; k < n; ++k) a[k] = std::sin(0.01 * k) + 0.1 * std::sin(1.3 * k);
  return a;
}

void BM_IntegrateSimpson(benchmark::State& state) {
  const auto a = signal(state.range(0));
  std::vector<double> out(a.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(integrateCumulative(IntegrationRule::Simpson, 1e-3, a, 0.0, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_IntegrateSimpson)->Arg(100000);

void BM_FirZeroPhase(benchmark::State& state) {
  FirFilter f;
  designLowPassFir({}, &f);
  const auto a = signal(state.range(0));
  std::vector<double> out(a.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(applyZeroPhase(f, a, out));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FirZeroPhase)->Arg(100000);

void BM_BiasFitTwoHours(benchmark::State& state) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 2e-5);
  std::vector<double> t(7201), y(7201);
  for (int k = 0; k <= 7200; ++k) {
    t[k] = k;
    y[k] = 2.37575 + 0.00978 * std::exp(-k / 25418.26) + n(rng);
  }
  for (auto _ : state) benchmark::DoNotOptimize(fitBiasModel(t, y));
}
BENCHMARK(BM_BiasFitTwoHours)->Unit(benchmark::kMillisecond);

void BM_SmootherEncoderAided(benchmark::State& state) {
  const size_t n = state.range(0);
  std::vector<double> t(n), enc(n, 0.0), x(n), v(n), as(n);
  const auto a = signal(n);
  for (size_t k = 0; k < n; ++k) t[k] = 1e-3 * k;
  SmootherOptions o;
  o.estimate_scale_factor = true;
  for (auto _ : state) benchmark::DoNotOptimize(smoothMotion({t, a, {}, enc}, o, {x, v, as, {}}));
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_SmootherEncoderAided)->Arg(2000);

}  // namespace
}  // namespace hexapose::imu

BENCHMARK_MAIN();
