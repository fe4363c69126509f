#include "hexapose/fk_peers/fk_bench.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>

#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::fk_peers {

bool ScenarioOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (poses < 1) return fail("poses must be >= 1");
  const double all[] = {tracking_position, tracking_rotation, cold_position,   cold_rotation,
                        imu_position,      imu_rotation,      stress_position, stress_rotation};
  for (double v : all) {
    if (!(v >= 0.0) || !std::isfinite(v)) return fail("scenario ranges and seed errors must be finite and >= 0");
  }
  if (!(stress_edge_fraction > 0.0 && stress_edge_fraction < 0.5))
    return fail("stress_edge_fraction must be in (0, 0.5)");
  if (!(stress_ratio_min > 0.0 && stress_ratio_min < stress_ratio_max && stress_ratio_max < 1.0)) {
    return fail("stress ratios need 0 < min < max < 1");
  }
  return true;
}

bool BenchOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (rounds < 1) return fail("rounds must be >= 1");
  if (!(success_position > 0.0) || !(success_rotation > 0.0) || !(length_tolerance > 0.0) ||
      !(inaccurate_bound > 0.0)) {
    return fail("tolerances must be > 0");
  }
  if (max_examples < 0) return fail("max_examples must be >= 0");
  return true;
}

namespace {

class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : rng_(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  Vec3 box(double half) { return {uniform(-half, half), uniform(-half, half), uniform(-half, half)}; }
  Vec3 unit() {
    std::normal_distribution<double> n;
    Vec3 v;
    do {
      v = Vec3(n(rng_), n(rng_), n(rng_));
    } while (v.norm() < 1e-9);
    return v.normalized();
  }
  Vec3 ball(double radius) { return unit() * radius * std::cbrt(uniform(0.0, 1.0)); }

 private:
  std::mt19937_64 rng_;
};

Pose offsetFromHome(const Geometry& g, const Vec3& d, const Vec3& rpy) {
  return {rotationFromRpy(rpy) * g.T_b_p_home.R, g.T_b_p_home.p + d};
}

Pose perturbed(Sampler& s, const Pose& T, double position, double rotation) {
  Vec6 xi;
  xi << position * s.unit(), rotation * s.unit();
  return retract(T, xi);
}

double strokeMargin(const Geometry& g, const StrutLengths& l) {
  return std::min((l.array() - g.strut_min).minCoeff(), (g.strut_max - l.array()).minCoeff());
}

BenchCase makeCase(const Geometry& g, const Pose& truth, const Pose& seed, CaseKind kind) {
  BenchCase c;
  c.T_b_p_true = truth;
  c.lengths = inverseKinematics(g, truth);
  c.T_b_p_seed = seed;
  c.kind = kind;
  c.singular_value_ratio = singularValueRatio(g, truth);
  return c;
}

// A pose on the segment from home towards (rho, phi) whose singular-value ratio is close to
// `target` (bisection on the first crossing), if the segment crosses it.
std::optional<Pose> nearSingularPose(const Geometry& g, const Vec3& rho, const Vec3& phi, double target) {
  auto at = [&](double t) { return Pose{expSO3(t * phi) * g.T_b_p_home.R, g.T_b_p_home.p + t * rho}; };
  constexpr int kSteps = 40;
  double t_prev = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double t = static_cast<double>(i) / kSteps;
    if (singularValueRatio(g, at(t)) < target) {
      double lo = t_prev, hi = t;  // ratio(lo) >= target > ratio(hi)
      for (int b = 0; b < 60; ++b) {
        const double mid = 0.5 * (lo + hi);
        (singularValueRatio(g, at(mid)) < target ? hi : lo) = mid;
      }
      const Pose T = at(hi);
      const StrutLengths l = inverseKinematics(g, T);
      if (!(l.minCoeff() > 1e-3)) return std::nullopt;
      return T;
    }
    t_prev = t;
  }
  return std::nullopt;
}

}  // namespace

std::vector<BenchCase> makeScenario(const Geometry& g, Scenario scenario, const ScenarioOptions& o) {
  Sampler s(o.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(scenario) + 1);
  std::vector<BenchCase> cases;
  cases.reserve(o.poses);
  const long max_attempts = 1000L * o.poses;
  auto workspacePose = [&]() -> std::optional<Pose> {
    for (long attempt = 0; attempt < max_attempts; ++attempt) {
      const Pose T = offsetFromHome(g, s.box(o.cold_position), s.box(o.cold_rotation));
      if (strokeViolations(g, inverseKinematics(g, T)) == 0) return T;
    }
    return std::nullopt;
  };
  if (scenario != Scenario::Stress) {
    for (int i = 0; i < o.poses; ++i) {
      const auto T = workspacePose();
      if (!T) break;
      Pose seed = g.T_b_p_home;
      if (scenario == Scenario::Tracking) seed = perturbed(s, *T, o.tracking_position, o.tracking_rotation);
      if (scenario == Scenario::Imu) seed = perturbed(s, *T, o.imu_position, o.imu_rotation);
      cases.push_back(makeCase(g, *T, seed, CaseKind::Workspace));
    }
    return cases;
  }
  // Stress: the first half near the stroke limits (seed home), the rest near singular
  // configurations (seed = truth + the imu error); interleaved so any prefix mixes both.
  const double edge = o.stress_edge_fraction * (g.strut_max - g.strut_min);
  long attempts = 0;
  for (int i = 0; i < o.poses && attempts < max_attempts; ++i) {
    if (i % 2 == 0) {
      while (attempts++ < max_attempts) {
        const Pose T = offsetFromHome(g, s.box(o.stress_position), s.box(o.stress_rotation));
        const StrutLengths l = inverseKinematics(g, T);
        if (strokeViolations(g, l) == 0 && strokeMargin(g, l) < edge) {
          cases.push_back(makeCase(g, T, g.T_b_p_home, CaseKind::StrokeEdge));
          break;
        }
      }
    } else {
      while (attempts++ < max_attempts) {
        const double target = std::exp(s.uniform(std::log(o.stress_ratio_min), std::log(o.stress_ratio_max)));
        const Vec3 rho = s.ball(2.0 * o.stress_position);
        const Vec3 phi = s.ball(std::numbers::pi);
        if (const auto T = nearSingularPose(g, rho, phi, target)) {
          cases.push_back(makeCase(g, *T, perturbed(s, *T, o.imu_position, o.imu_rotation), CaseKind::NearSingular));
          break;
        }
      }
    }
  }
  return cases;
}

double clockOverheadNs() {
  using clock = std::chrono::steady_clock;
  std::vector<double> d(1001);
  for (auto& v : d) {
    const auto t0 = clock::now();
    const auto t1 = clock::now();
    v = std::chrono::duration<double, std::nano>(t1 - t0).count();
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

namespace {

struct Judged {
  Outcome outcome;
  double position_error;
  double rotation_error;
  double length_residual;
};

Judged judge(const Geometry& g, const BenchCase& c, const SolveResult& r, const BenchOptions& o) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Judged j{Outcome::ReportedFailure, inf, inf, inf};
  if (r.T_b_p.allFinite()) {
    const Vec6 xi = poseError(c.T_b_p_true, r.T_b_p);
    j.position_error = xi.head<3>().norm();
    j.rotation_error = xi.tail<3>().norm();
    j.length_residual = (inverseKinematics(g, r.T_b_p) - c.lengths).cwiseAbs().maxCoeff();
    if (!std::isfinite(j.position_error)) j.position_error = inf;
    if (!std::isfinite(j.rotation_error)) j.rotation_error = inf;
    if (!std::isfinite(j.length_residual)) j.length_residual = inf;
  }
  if (r.status != SolveStatus::Converged) {
    j.outcome = Outcome::ReportedFailure;
  } else if (!(j.length_residual <= o.length_tolerance)) {
    j.outcome = Outcome::SilentFailure;
  } else if (j.position_error < o.success_position && j.rotation_error < o.success_rotation) {
    j.outcome = Outcome::Success;
  } else if (j.position_error < o.inaccurate_bound && j.rotation_error < o.inaccurate_bound) {
    j.outcome = Outcome::Inaccurate;
  } else {
    j.outcome = Outcome::OtherSolution;
  }
  return j;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto index = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(index, v.size() - 1)];
}

}  // namespace

std::vector<BenchResult> runBench(const Geometry& g, std::span<FkSolver* const> solvers, Scenario scenario,
                                  std::span<const BenchCase> cases, const BenchOptions& o) {
  using clock = std::chrono::steady_clock;
  const size_t n = cases.size();
  const size_t m = solvers.size();
  std::vector<BenchResult> out(m);
  for (size_t s = 0; s < m; ++s) {
    out[s].solver = solvers[s]->name();
    out[s].scenario = toString(scenario);
    out[s].solves = static_cast<int>(n);
  }
  if (n == 0) return out;

  // Untimed pass: outcomes and allocations. One priming solve first, so lazily created
  // workspaces are not charged to the per-solve count.
  std::vector<SolveResult> results(n);
  for (size_t s = 0; s < m; ++s) {
    FkSolver& solver = *solvers[s];
    results[0] = solver.solve(cases[0].lengths, cases[0].T_b_p_seed);
    const std::uint64_t a0 = o.allocation_count != nullptr ? o.allocation_count() : 0;
    for (size_t i = 0; i < n; ++i) results[i] = solver.solve(cases[i].lengths, cases[i].T_b_p_seed);
    const std::uint64_t a1 = o.allocation_count != nullptr ? o.allocation_count() : 0;
    BenchResult& r = out[s];
    if (o.allocation_count != nullptr) r.allocations_per_solve = static_cast<double>(a1 - a0) / static_cast<double>(n);

    std::map<std::string, int> statuses;
    long iteration_sum = 0;
    int successes = 0;
    for (size_t i = 0; i < n; ++i) {
      const SolveResult& res = results[i];
      const Judged j = judge(g, cases[i], res, o);
      iteration_sum += res.iterations;
      r.max_iterations = std::max(r.max_iterations, res.iterations);
      r.worst_position_error_m = std::max(r.worst_position_error_m, j.position_error);
      r.worst_rotation_error_rad = std::max(r.worst_rotation_error_rad, j.rotation_error);
      r.worst_length_residual_m = std::max(r.worst_length_residual_m, j.length_residual);
      switch (j.outcome) {
        case Outcome::Success:
          ++successes;
          continue;
        case Outcome::ReportedFailure:
          ++r.reported_failures;
          ++statuses[res.detail];
          break;
        case Outcome::Inaccurate:
          ++r.inaccurate;
          ++statuses[std::string("inaccurate:") + res.detail];
          break;
        case Outcome::OtherSolution:
          ++r.other_solutions;
          ++statuses[std::string("other_solution:") + res.detail];
          break;
        case Outcome::SilentFailure:
          ++r.silent_failures;
          ++statuses[std::string("silent:") + res.detail];
          break;
      }
      if (static_cast<int>(r.examples.size()) < o.max_examples) {
        r.examples.push_back({static_cast<int>(i), cases[i].kind, j.outcome, res.status, res.detail, j.position_error,
                              j.rotation_error, j.length_residual});
      }
    }
    r.mean_iterations = static_cast<double>(iteration_sum) / static_cast<double>(n);
    r.success_rate = static_cast<double>(successes) / static_cast<double>(n);
    for (const auto& [detail, count] : statuses) r.failure_statuses.push_back({detail, count});
  }

  // Timed passes, solvers interleaved so slow drifts of the machine hit all of them alike.
  const double overhead = clockOverheadNs();
  std::vector<std::vector<double>> samples(m, std::vector<double>(n * static_cast<size_t>(o.rounds)));
  double sink = 0.0;
  for (int round = 0; round < o.rounds; ++round) {
    for (size_t s = 0; s < m; ++s) {
      FkSolver& solver = *solvers[s];
      double* t = samples[s].data() + static_cast<size_t>(round) * n;
      for (size_t i = 0; i < n; ++i) {
        const auto t0 = clock::now();
        const SolveResult res = solver.solve(cases[i].lengths, cases[i].T_b_p_seed);
        const auto t1 = clock::now();
        sink += res.T_b_p.p.x();
        t[i] = std::max(0.0, std::chrono::duration<double, std::nano>(t1 - t0).count() - overhead) * 1e-3;
      }
    }
  }
  for (size_t s = 0; s < m; ++s) {
    out[s].median_us = quantile(samples[s], 0.5);
    out[s].p99_us = quantile(samples[s], 0.99);
  }
  for (size_t s = 0; s < m; ++s) {
    if (out[s].solver != "hexapose") continue;
    for (auto& r : out) {
      if (out[s].median_us > 0.0) r.ratio_to_hexapose = r.median_us / out[s].median_us;
    }
  }
  // Keeps the solves observable; never true for finite poses.
  if (sink == std::numeric_limits<double>::infinity()) out[0].examples.clear();
  return out;
}

ModesBenchResult benchAssemblyModes(const Geometry& g, const Pose& T_b_p, const AssemblyModeOptions& options,
                                    int repeats) {
  using clock = std::chrono::steady_clock;
  const StrutLengths lengths = inverseKinematics(g, T_b_p);
  ModesBenchResult r;
  std::vector<double> ms;
  AssemblyModes modes;
  for (int i = 0; i < std::max(1, repeats); ++i) {
    const auto t0 = clock::now();
    modes = allAssemblyModes(g, lengths, options);
    const auto t1 = clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  r.modes = static_cast<int>(modes.modes.size());
  r.starts = modes.starts;
  r.median_ms = quantile(ms, 0.5);
  for (const auto& mode : modes.modes) {
    const Vec6 xi = poseError(T_b_p, mode.T_b_p);
    if (xi.head<3>().norm() < 1e-6 && xi.tail<3>().norm() < 1e-6) r.found_reference = true;
  }
  return r;
}

}  // namespace hexapose::fk_peers
