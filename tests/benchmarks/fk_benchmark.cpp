// Google Benchmark of hexapose's Newton FK: a seed from the previous control cycle
// (1 mm, 1 mrad away: `Tracking`) and from the home pose (`FromHome`), over 1000 poses
// sampled in +-100 mm, +-15 deg. Counters: mean Newton iterations per solve.
//   build/release/tests/fk_benchmark --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>
#include <vector>

#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace {
using namespace hexapose;

struct Case {
  StrutLengths lengths;
  Pose seed;
};

std::vector<Case> makeCases(bool tracking) {
  const Geometry g = defaultMachineToolGeometry();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> dp(-0.1, 0.1),
      da(-15.0 * std::numbers::pi / 180, 15.0 * std::numbers::pi / 180);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Case> cases;
  for (int i = 0; i < 1000; ++i) {
    const Pose truth{g.T_b_p_home.R * rotationFromRpy(Vec3(da(rng), da(rng), da(rng))),
                     g.T_b_p_home.p + Vec3(dp(rng), dp(rng), dp(rng))};
    Vec6 xi;
    Vec3 dir_p(unit(rng), unit(rng), unit(rng)), dir_r(unit(rng), unit(rng), unit(rng));
    xi << 1e-3 * dir_p.normalized(), 1e-3 * dir_r.normalized();
    cases.push_back({inverseKinematics(g, truth), tracking ? retract(truth, xi) : g.T_b_p_home});
  }
  return cases;
}

void run(benchmark::State& state, bool tracking) {
  const Geometry g = defaultMachineToolGeometry();
  const std::vector<Case> cases = makeCases(tracking);
  size_t i = 0;
  long iterations = 0, solves = 0, failures = 0;
  for (auto _ : state) {
    const Case& c = cases[i];
    Pose T;
    const FkSummary s = forwardKinematics(g, c.lengths, c.seed, &T);
    benchmark::DoNotOptimize(T);
    iterations += s.iterations;
    failures += s.converged() ? 0 : 1;
    ++solves;
    i = (i + 1 == cases.size()) ? 0 : i + 1;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
  state.counters["failures"] = static_cast<double>(failures);
}

void Tracking(benchmark::State& state) { run(state, true); }
void FromHome(benchmark::State& state) { run(state, false); }
BENCHMARK(Tracking);
BENCHMARK(FromHome);
}  // namespace

BENCHMARK_MAIN();
