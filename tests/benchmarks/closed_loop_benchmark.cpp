// Figures of issue 10's closed loop that need many runs (hexapose estimate --closed-loop runs one).
//
// Sweep (the robustness target): over seeds FIRST..FIRST+N-1 of each scenario, the controller's
// compliance model as it is (the nominal one or --machine FILE) and with each compliance
// parameter of StrutFlexModel (mass_over_stiffness, inertia_over_mass, damping_time) off by
// -30 % and +30 %, alone and all three together. Per scenario and model case it prints the
// worst ratio corrected / uncorrected of every column of the TCP table over the seeds, the
// number of runs whose corrected error exceeds the uncorrected one in any column, the loop
// margins of the plant whose compliance is off by that factor (modes w / sqrt(f), damping
// ratio scaled with the damping time) and the median CPU real-time factor of the closed loop.
//
// Decomposition (--decompose): one seed of one scenario, the corrected contour error split
// into (a) its static part, the contour RMS of the mean TCP error vector over the moving
// samples, and the rest; (b) the estimator's own error (fused TCP against the true one) and
// what the law sees (fused TCP against the commanded one), split the same way; then
// diagnostic runs that each remove one cause: the plant without backlash, the plant with the
// drawing's mass, inertia, centre of mass and stiffness (no static sag mismatch), the law
// without its integral, without its feed-forward, and the controller given the as-built flex
// (the simulator's truth: a diagnostic only, never a controller's input).
//
//   closed_loop_benchmark [--scenario FILE]... [--seeds N] [--first-seed S] [--machine FILE]
//                         [--deadband M] [--integral-gain K] [--decompose] [--seed S]
//                         [--case NAME]... [--per-seed] [--trace FILE] [--static]
//                         [--compliance-tolerance T]
// --case "m/k x1.3" limits the sweep to the named model cases; --per-seed prints each seed whose
// corrected run is worse (its five ratios); --trace FILE writes one run's per-sample errors;
// --static prints the static sag split of the correction law at home (no simulation).
// Default scenarios: hexapod-100mm and hexapod-contour, 20 seeds from 1. Prints; asserts
// nothing (a tool, not a test). The brief CI run (--benchmark_min_time=...) runs one seed of
// hexapod-100mm with the nominal model only.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "hexapose/experiments/closed_loop.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "load_average.hpp"

namespace {
using namespace hexapose;

using test::loadAverage;

/// The controller's model when no machine file is given: the drawing's, as runClosedLoop builds it.
fusion::MachineModel drawingModel(const sim::HexapodScenario& s) {
  const sim::HexapodNominal d = s.nominal();
  fusion::MachineModel m = fusion::nominalMachineModel(d.platform_mass, d.platform_inertia, d.strut_stiffness,
                                                       d.strut_damping, d.encoder_backlash, d.T_p_i.p);
  m.sag = {d.sag_mass, d.sag_stiffness};
  return m;
}

/// The as-built flex of the plant (the simulator's truth) in the controller's model: a diagnostic.
fusion::MachineModel asBuiltFlexModel(const sim::HexapodScenario& s) {
  fusion::MachineModel m = drawingModel(s);
  Vec6 k, c;
  sim::trueStrutProperties(s, &k, &c);
  const double mass = s.as_built.platform_mass > 0.0 ? s.as_built.platform_mass : s.platform_mass;
  const Vec3 inertia =
      (s.as_built.platform_inertia.array() > 0.0).all() ? s.as_built.platform_inertia : s.platform_inertia;
  m.flex.mass_over_stiffness = mass * k.cwiseInverse();
  m.flex.inertia_over_mass = inertia / mass;
  m.flex.p_p_cg = s.as_built.p_p_cg;
  m.flex.damping_time = c.cwiseQuotient(k);
  m.source = "as-built flex (diagnostic)";
  return m;
}

struct ModelCase {
  const char* name;
  double f_mass_over_stiffness, f_inertia_over_mass, f_damping_time;
};

const ModelCase kCases[] = {
    {"as given", 1.0, 1.0, 1.0}, {"all x0.7", 0.7, 0.7, 0.7}, {"all x1.3", 1.3, 1.3, 1.3},
    {"m/k x0.7", 0.7, 1.0, 1.0}, {"m/k x1.3", 1.3, 1.0, 1.0}, {"I/m x0.7", 1.0, 0.7, 1.0},
    {"I/m x1.3", 1.0, 1.3, 1.0}, {"c/k x0.7", 1.0, 1.0, 0.7}, {"c/k x1.3", 1.0, 1.0, 1.3},
};

fusion::MachineModel scaled(fusion::MachineModel m, const ModelCase& c) {
  m.flex.mass_over_stiffness *= c.f_mass_over_stiffness;
  m.flex.inertia_over_mass *= c.f_inertia_over_mass;
  m.flex.damping_time *= c.f_damping_time;
  return m;
}

/// The loop plant of a machine whose compliance is f times the one the margins assume:
/// w_i = sqrt(k / m) scales by 1 / sqrt(f_m/k), zeta_i = w_i c / (2 k) with c / k.
fusion::LoopPlant scaledPlant(fusion::LoopPlant p, const ModelCase& c) {
  const double fw = 1.0 / std::sqrt(c.f_mass_over_stiffness);
  p.mode_hz *= fw;
  p.damping_ratio *= fw * c.f_damping_time;
  return p;
}

double column(const experiments::TcpErrorRow& r, int k) {
  switch (k) {
    case 0:
      return r.pos_rms_m;
    case 1:
      return r.pos_max_m;
    case 2:
      return r.rot_rms_rad;
    case 3:
      return r.rot_max_rad;
    default:
      return r.contour_rms_m;
  }
}
constexpr int kColumns = 5;

struct Options {
  std::vector<std::string> scenarios;
  int seeds = 20;
  int first_seed = 1;
  std::string machine;
  double deadband = -1.0, integral_gain = -1.0;
  double compliance_tolerance = -1.0;  ///< --compliance-tolerance; < 0: the law's default (the file's 3 sigma)
  bool decompose = false;
  long long seed = -1;
  bool brief = false;
  std::vector<std::string> cases;  ///< --case NAME (repeatable): only these model cases; empty = all
  bool per_seed = false;           ///< --per-seed: one line per seed whose corrected run is worse
  std::string trace;               ///< --trace FILE: per-sample TCP errors of one seed and case
  bool static_split = false;       ///< --static: the static sag split at home (no simulation)
};

bool selected(const Options& o, const ModelCase& c) {
  return o.cases.empty() || std::find(o.cases.begin(), o.cases.end(), std::string(c.name)) != o.cases.end();
}

experiments::ClosedLoopOptions lawOptions(const Options& o) {
  experiments::ClosedLoopOptions c;
  if (o.deadband >= 0.0) c.law.integral_deadband = o.deadband;
  if (o.integral_gain >= 0.0) c.law.integral_gain = o.integral_gain;
  if (!o.machine.empty()) c.law.static_sag_correction = true;  // as hexapose estimate --machine
  if (o.compliance_tolerance >= 0.0) c.law.compliance_tolerance = o.compliance_tolerance;
  return c;
}

int sweep(const Options& o) {
  std::printf("closed-loop sweep: seeds %d..%d, controller model %s, law: integral %s, dead band %s; load %s\n\n",
              o.first_seed, o.first_seed + o.seeds - 1, o.machine.empty() ? "nominal" : o.machine.c_str(),
              o.integral_gain >= 0.0 ? std::to_string(o.integral_gain).c_str() : "default",
              o.deadband >= 0.0 ? std::to_string(o.deadband).c_str() : "default", loadAverage().c_str());
  std::printf(
      "| scenario | model | runs | worse | worst corrected / uncorrected: pos RMS | pos max | rot RMS | "
      "rot max | contour RMS | mean contour ratio | gain margin [dB] | phase margin [deg] | RTF (CPU, "
      "median) | compliance tolerance |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int total_worse = 0;
  double worst_gm = 1e300, worst_pm = 1e300;
  for (const std::string& path : o.scenarios) {
    const io::ScenarioConfig config = io::loadScenario(path);
    if (!config.hexapod) {
      std::fprintf(stderr, "closed_loop_benchmark: %s: key 'kind': needs a hexapod scenario\n", path.c_str());
      return 2;
    }
    const sim::HexapodScenario& scenario = *config.hexapod;
    const fusion::MachineModel base = o.machine.empty() ? drawingModel(scenario) : io::loadMachine(o.machine);
    const int cases = o.brief ? 1 : static_cast<int>(std::size(kCases));
    std::vector<experiments::TcpErrorRow> uncorrected(o.seeds);
    std::vector<bool> have_uncorrected(o.seeds, false);
    for (int c = 0; c < cases; ++c) {
      if (!selected(o, kCases[c])) continue;
      double worst[kColumns] = {0, 0, 0, 0, 0};
      double contour_ratio_sum = 0.0;
      int worse = 0;
      std::vector<double> rtf;
      double tolerance = 0.0;
      experiments::ClosedLoopOptions options = lawOptions(o);
      options.machine = scaled(base, kCases[c]);
      options.machine->source = kCases[c].name;
      for (int s = 0; s < o.seeds; ++s) {
        const uint64_t seed = static_cast<uint64_t>(o.first_seed + s);
        options.run_open_loop = !have_uncorrected[s];  // the open loop does not depend on the controller
        const experiments::ClosedLoopResult r = experiments::runClosedLoop(scenario, seed, options);
        if (!r.ok()) {
          std::fprintf(stderr, "closed_loop_benchmark: %s seed %llu, model %s: %s\n", config.name.c_str(),
                       static_cast<unsigned long long>(seed), kCases[c].name, r.message.c_str());
          return 1;
        }
        if (s == 0) tolerance = r.compliance_tolerance;
        if (!have_uncorrected[s]) uncorrected[s] = r.table.front();
        have_uncorrected[s] = true;
        const experiments::TcpErrorRow& corrected = r.table.back();
        bool any_worse = false;
        for (int k = 0; k < kColumns; ++k) {
          const double ratio = column(corrected, k) / column(uncorrected[s], k);
          worst[k] = std::max(worst[k], ratio);
          if (column(corrected, k) > column(uncorrected[s], k)) any_worse = true;
        }
        if (o.per_seed && any_worse) {
          std::printf("  worse: %s %s seed %llu: ratios", config.name.c_str(), kCases[c].name,
                      static_cast<unsigned long long>(seed));
          for (int k = 0; k < kColumns; ++k) std::printf(" %.4f", column(corrected, k) / column(uncorrected[s], k));
          std::printf("\n");
        }
        contour_ratio_sum += corrected.contour_rms_m / uncorrected[s].contour_rms_m;
        worse += any_worse ? 1 : 0;
        rtf.push_back(r.closed_loop_speed_cpu);
      }
      std::nth_element(rtf.begin(), rtf.begin() + rtf.size() / 2, rtf.end());
      const fusion::LoopPlant plant = scaledPlant(experiments::nominalLoopPlant(scenario), kCases[c]);
      fusion::CorrectionLawOptions law = options.law;
      law.sample_period = plant.sample_period;
      law.servo_bandwidth_hz = plant.servo_bandwidth_hz;
      const fusion::LoopMargins m = fusion::loopMargins(plant, law);
      worst_gm = std::min(worst_gm, m.gain_margin_db);
      worst_pm = std::min(worst_pm, m.phase_margin_deg);
      total_worse += worse;
      std::printf("| %s | %s | %d | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.1f | %.1f | %.1f | %.4f |\n",
                  config.name.c_str(), kCases[c].name, o.seeds, worse, worst[0], worst[1], worst[2], worst[3], worst[4],
                  contour_ratio_sum / o.seeds, m.gain_margin_db, m.phase_margin_deg, rtf[rtf.size() / 2], tolerance);
      std::fflush(stdout);
    }
  }
  std::printf(
      "\nruns whose corrected error exceeds the uncorrected one in any column: %d; smallest margins %.1f dB, "
      "%.1f deg (required 6 dB, 45 deg)\n",
      total_worse, worst_gm, worst_pm);
  return 0;
}

/// The mean TCP error vector over the samples the contour error counts (commanded TCP speed
/// >= 1 mm/s, as experiments::tcpErrorRow).
Vec3 meanMovingError(const std::vector<Pose>& T_b_p, const std::vector<Pose>& T_b_p_reference, const Vec3& p_p_tcp,
                     double T) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (size_t i = 1; i + 1 < std::min(T_b_p.size(), T_b_p_reference.size()); ++i) {
    const Vec3 v = (T_b_p_reference[i + 1].act(p_p_tcp) - T_b_p_reference[i - 1].act(p_p_tcp)) / (2.0 * T);
    if (v.norm() < 1e-3) continue;
    sum += T_b_p[i].act(p_p_tcp) - T_b_p_reference[i].act(p_p_tcp);
    ++n;
  }
  return n > 0 ? Vec3(sum / n) : Vec3::Zero();
}

/// The reference poses moved by the constant TCP offset d (sign +1) or the poses minus it (-1).
std::vector<Pose> shifted(std::vector<Pose> poses, const Vec3& d) {
  for (Pose& T : poses) T.p += d;
  return poses;
}

struct Split {
  double total = 0.0, static_part = 0.0, rest = 0.0, pos_rms = 0.0;
};

/// Contour RMS of x against the reference path, of its mean offset alone and of x minus it.
Split split(const std::vector<Pose>& x, const std::vector<Pose>& reference, const Vec3& p_p_tcp, double T) {
  const Vec3 d = meanMovingError(x, reference, p_p_tcp, T);
  Split s;
  const experiments::TcpErrorRow all = experiments::tcpErrorRow("", x, reference, p_p_tcp, T);
  s.total = all.contour_rms_m;
  s.pos_rms = all.pos_rms_m;
  s.static_part = experiments::tcpErrorRow("", shifted(reference, d), reference, p_p_tcp, T).contour_rms_m;
  s.rest = experiments::tcpErrorRow("", shifted(x, -d), reference, p_p_tcp, T).contour_rms_m;
  return s;
}

int decompose(const Options& o) {
  const std::string& path = o.scenarios.front();
  const io::ScenarioConfig config = io::loadScenario(path);
  if (!config.hexapod) {
    std::fprintf(stderr, "closed_loop_benchmark: %s: key 'kind': needs a hexapod scenario\n", path.c_str());
    return 2;
  }
  const sim::HexapodScenario& scenario = *config.hexapod;
  const uint64_t seed = o.seed >= 0 ? static_cast<uint64_t>(o.seed) : config.seed;
  const double T = 1.0 / scenario.sample_rate_hz;
  const Vec3 p_p_tcp = scenario.geometry.p_p_tcp;
  const experiments::ClosedLoopOptions base = [&] {
    experiments::ClosedLoopOptions c = lawOptions(o);
    if (!o.machine.empty()) c.machine = io::loadMachine(o.machine);
    return c;
  }();
  std::printf("closed-loop decomposition: scenario %s, seed %llu, controller model %s; load %s\n\n",
              config.name.c_str(), static_cast<unsigned long long>(seed),
              o.machine.empty() ? "nominal" : o.machine.c_str(), loadAverage().c_str());

  const experiments::ClosedLoopResult r = experiments::runClosedLoop(scenario, seed, base);
  if (!r.ok()) {
    std::fprintf(stderr, "closed_loop_benchmark: %s\n", r.message.c_str());
    return 1;
  }
  const Split cor = split(r.closed_loop.T_b_p, r.closed_loop.T_b_p_commanded, p_p_tcp, T);
  const Split open = split(r.open_loop.T_b_p, r.open_loop.T_b_p_commanded, p_p_tcp, T);
  const Split est = split(r.T_b_p_fused, r.closed_loop.T_b_p, p_p_tcp, T);
  const Split seen = split(r.T_b_p_fused, r.closed_loop.T_b_p_commanded, p_p_tcp, T);
  const Vec3 d = meanMovingError(r.closed_loop.T_b_p, r.closed_loop.T_b_p_commanded, p_p_tcp, T);
  const Vec3 d_seen = meanMovingError(r.T_b_p_fused, r.closed_loop.T_b_p_commanded, p_p_tcp, T);
  std::printf(
      "contour error [um] (RMS; static = the contour RMS of the mean TCP error vector, rest = of the error "
      "minus it)\n\n| signal | total | static | rest | pos RMS |\n|---|---|---|---|---|\n");
  auto row = [](const char* name, const Split& s) {
    std::printf("| %s | %.3f | %.3f | %.3f | %.3f |\n", name, s.total * 1e6, s.static_part * 1e6, s.rest * 1e6,
                s.pos_rms * 1e6);
  };
  row("uncorrected: true - commanded", open);
  row("corrected: true - commanded", cor);
  row("corrected: fused - true (estimator error)", est);
  row("corrected: fused - commanded (what the law sees)", seen);
  std::printf("\nmean TCP error vector (b) [um]: true %.3f %.3f %.3f, fused %.3f %.3f %.3f\n\n", d.x() * 1e6,
              d.y() * 1e6, d.z() * 1e6, d_seen.x() * 1e6, d_seen.y() * 1e6, d_seen.z() * 1e6);

  struct Variant {
    const char* name;
    sim::HexapodScenario plant;
    experiments::ClosedLoopOptions options;
  };
  std::vector<Variant> variants;
  variants.push_back({"as shipped", scenario, base});
  {
    Variant v{"plant without backlash", scenario, base};
    v.plant.as_built.backlash = Vec6::Zero();  // the estimator still assumes the data sheet's play
    variants.push_back(v);
  }
  {
    Variant v{"plant with the drawing's mass, inertia, CoM, stiffness", scenario, base};
    v.plant.as_built.platform_mass = 0.0;
    v.plant.as_built.platform_inertia = Vec3::Zero();
    v.plant.as_built.p_p_cg = Vec3::Zero();
    v.plant.as_built.stiffness_factor = Vec6::Ones();
    variants.push_back(v);
  }
  {
    Variant v{"law without integral", scenario, base};
    v.options.law.integral_gain = 0.0;
    variants.push_back(v);
  }
  {
    Variant v{"law without feed-forward", scenario, base};
    v.options.law.feed_forward = false;
    variants.push_back(v);
  }
  {
    Variant v{"law with dead band 0", scenario, base};
    v.options.law.integral_deadband = 0.0;
    variants.push_back(v);
  }
  {
    Variant v{"controller given the as-built flex (diagnostic)", scenario, base};
    v.options.machine = asBuiltFlexModel(scenario);
    v.options.law.static_sag_correction = true;
    variants.push_back(v);
  }
  std::printf(
      "| run | uncorrected contour | corrected contour | ratio | static | rest | estimator error contour | "
      "corrected pos RMS | rot RMS u / c [urad] |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Variant& v : variants) {
    const experiments::ClosedLoopResult x = experiments::runClosedLoop(v.plant, seed, v.options);
    if (!x.ok()) {
      std::printf("| %s | failed: %s |\n", v.name, x.message.c_str());
      continue;
    }
    const Split c = split(x.closed_loop.T_b_p, x.closed_loop.T_b_p_commanded, p_p_tcp, T);
    const Split e = split(x.T_b_p_fused, x.closed_loop.T_b_p, p_p_tcp, T);
    const double u = x.table.front().contour_rms_m;
    std::printf("| %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f / %.2f |\n", v.name, u * 1e6,
                c.total * 1e6, c.total / u, c.static_part * 1e6, c.rest * 1e6, e.total * 1e6, c.pos_rms * 1e6,
                x.table.front().rot_rms_rad * 1e6, x.table.back().rot_rms_rad * 1e6);
    std::fflush(stdout);
  }
  return 0;
}

/// --trace FILE: one seed (--seed, default the scenario's) and one model case (the first --case,
/// default "as given") of the first scenario; per sample the TCP position error [m, in b] and the
/// rotation error log(R_c^T R) [rad, in p] of the open and the closed loop, the fused pose's
/// error against the commanded one and the correction handed back [m].
int trace(const Options& o) {
  const io::ScenarioConfig config = io::loadScenario(o.scenarios.front());
  if (!config.hexapod) {
    std::fprintf(stderr, "closed_loop_benchmark: %s: key 'kind': needs a hexapod scenario\n", o.scenarios[0].c_str());
    return 2;
  }
  const sim::HexapodScenario& scenario = *config.hexapod;
  const uint64_t seed = o.seed >= 0 ? static_cast<uint64_t>(o.seed) : config.seed;
  const ModelCase* model_case = &kCases[0];
  for (const ModelCase& c : kCases) {
    if (!o.cases.empty() && o.cases.front() == c.name) model_case = &c;
  }
  experiments::ClosedLoopOptions options = lawOptions(o);
  options.machine = scaled(o.machine.empty() ? drawingModel(scenario) : io::loadMachine(o.machine), *model_case);
  const experiments::ClosedLoopResult r = experiments::runClosedLoop(scenario, seed, options);
  if (!r.ok()) {
    std::fprintf(stderr, "closed_loop_benchmark: %s\n", r.message.c_str());
    return 1;
  }
  std::FILE* f = std::fopen(o.trace.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "closed_loop_benchmark: cannot write %s\n", o.trace.c_str());
    return 2;
  }
  const Vec3 p_p_tcp = scenario.geometry.p_p_tcp;
  std::fprintf(f, "t,ux,uy,uz,urx,ury,urz,cx,cy,cz,crx,cry,crz,fx,fy,fz,frx,fry,frz,u1,u2,u3,u4,u5,u6\n");
  const size_t n = std::min(r.open_loop.t.size(), r.closed_loop.t.size());
  for (size_t i = 0; i < n; ++i) {
    auto errors = [&](const Pose& T, const Pose& T_c) {
      const Vec3 e = T.act(p_p_tcp) - T_c.act(p_p_tcp);
      const Vec3 phi = logSO3(T_c.R.transpose() * T.R);
      std::fprintf(f, ",%.6e,%.6e,%.6e,%.6e,%.6e,%.6e", e.x(), e.y(), e.z(), phi.x(), phi.y(), phi.z());
    };
    std::fprintf(f, "%.4f", r.closed_loop.t[i]);
    errors(r.open_loop.T_b_p[i], r.open_loop.T_b_p_commanded[i]);
    errors(r.closed_loop.T_b_p[i], r.closed_loop.T_b_p_commanded[i]);
    errors(i < r.T_b_p_fused.size() ? r.T_b_p_fused[i] : r.closed_loop.T_b_p_commanded[i],
           r.closed_loop.T_b_p_commanded[i]);
    const StrutLengths u = i < r.corrections.size() ? r.corrections[i] : StrutLengths::Zero();
    for (int k = 0; k < 6; ++k) std::fprintf(f, ",%.6e", u[k]);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  std::printf("wrote %s: %s seed %llu, model %s\n", o.trace.c_str(), config.name.c_str(),
              static_cast<unsigned long long>(seed), model_case->name);
  return 0;
}

/// --static: the static sag split of correction_law.hpp along the scenario's commanded path
/// (every 10 ms of the first seed's open-loop run), for the controller's model (nominal or
/// --machine) and, as a diagnostic, the as-built truth: at the TCP [um], S the controller's
/// sag feed-forward, d = F_true - S the true static error; per model case beta = <F, S> / <S, S>
/// (its range over the path), c, and the RMS over the path of the static error left by the
/// robust correction u and by the trusted F - S, in 3-D and in the x-y plane of b.
int staticSplit(const Options& o) {
  const io::ScenarioConfig config = io::loadScenario(o.scenarios.front());
  if (!config.hexapod) return 2;
  const sim::HexapodScenario& scenario = *config.hexapod;
  const Geometry& g = scenario.geometry;
  const Vec3 g_b(0.0, 0.0, -9.81);
  const sim::HexapodRunResult run = sim::runHexapod(scenario, static_cast<uint64_t>(o.first_seed), 0);
  const fusion::MachineModel base = o.machine.empty() ? drawingModel(scenario) : io::loadMachine(o.machine);
  const fusion::MachineModel truth = asBuiltFlexModel(scenario);
  const fusion::CorrectionLawOptions law = lawOptions(o).law;
  auto toleranceOf = [&](const fusion::MachineModel& m) {  // the file's 3 sigma unless given
    return fusion::CorrectionLaw(g, m, g_b, law).complianceTolerance();
  };
  const double t0 = toleranceOf(base);
  std::printf("static sag split along %s (%zu samples), model %s, tolerance %.2f\n\n", config.name.c_str(),
              run.T_b_p_commanded.size() / 10, base.source.c_str(), t0);
  std::printf(
      "| model case | beta min..max | c min..max | left by robust u: 3-D RMS | x-y RMS | by trusted F - S: 3-D | x-y | "
      "uncorrected d: 3-D | x-y | S at TCP: 3-D | x-y |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const ModelCase& c : kCases) {
    if (c.f_mass_over_stiffness == 1.0 && std::string(c.name) != "as given") continue;
    const fusion::MachineModel m = scaled(base, c);
    const double t = toleranceOf(m);
    double b_lo = 1e9, b_hi = -1e9, c_lo = 1e9, c_hi = -1e9;
    double r3 = 0, rxy = 0, q3 = 0, qxy = 0, d3 = 0, dxy = 0, s3 = 0, sxy = 0;
    int n = 0;
    for (size_t i = 0; i < run.T_b_p_commanded.size(); i += 10) {
      const Pose& T = run.T_b_p_commanded[i];
      Mat66 J;
      inverseKinematics(g, T, nullptr, &J);
      const Eigen::PartialPivLU<Mat66> lu(J);
      auto tcp = [&](const StrutLengths& l) {  // in b
        const Vec6 xi = lu.solve(l);
        return Vec3(T.R * (xi.head<3>() + xi.tail<3>().cross(g.p_p_tcp)));
      };
      fusion::PlatformLoad w;
      w.f_p_cg = -(T.R.transpose() * g_b);
      StrutLengths F, F_true, S;
      fusion::strutFlex(m.flex, J, w, &F);
      fusion::strutFlex(truth.flex, J, w, &F_true);
      fusion::sagFeedForward(base.sag, T, J, g_b, &S);
      fusion::StaticSagSplit split;  // the law's own split (u = F_perp + c S)
      fusion::robustStaticSag(J, g.p_p_tcp, F, S, t, &split);
      const Vec3 e_S = tcp(S);
      const double beta = split.sag_ratio, k = split.sag_coefficient;
      const Vec3 r = tcp(F_true - S - split.correction), q = tcp(F_true - F), d = tcp(F_true - S);
      b_lo = std::min(b_lo, beta), b_hi = std::max(b_hi, beta), c_lo = std::min(c_lo, k), c_hi = std::max(c_hi, k);
      r3 += r.squaredNorm(), rxy += r.head<2>().squaredNorm(), q3 += q.squaredNorm(), qxy += q.head<2>().squaredNorm();
      d3 += d.squaredNorm(), dxy += d.head<2>().squaredNorm(), s3 += e_S.squaredNorm(),
          sxy += e_S.head<2>().squaredNorm();
      ++n;
    }
    auto rms = [n](double x) { return std::sqrt(x / n) * 1e6; };
    std::printf("| %s | %.4f..%.4f | %.4f..%.4f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n", c.name,
                b_lo, b_hi, c_lo, c_hi, rms(r3), rms(rxy), rms(q3), rms(qxy), rms(d3), rms(dxy), rms(s3), rms(sxy));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const std::string dir = HEXAPOSE_SOURCE_DIR "/config/scenarios/";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "closed_loop_benchmark: %s needs a value\n", flag);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenario") {
      o.scenarios.push_back(value("--scenario"));
    } else if (a == "--seeds") {
      o.seeds = std::atoi(value("--seeds"));
    } else if (a == "--first-seed") {
      o.first_seed = std::atoi(value("--first-seed"));
    } else if (a == "--seed") {
      o.seed = std::atoll(value("--seed"));
    } else if (a == "--machine") {
      o.machine = value("--machine");
    } else if (a == "--deadband") {
      o.deadband = std::atof(value("--deadband"));
    } else if (a == "--integral-gain") {
      o.integral_gain = std::atof(value("--integral-gain"));
    } else if (a == "--case") {
      o.cases.push_back(value("--case"));
    } else if (a == "--per-seed") {
      o.per_seed = true;
    } else if (a == "--compliance-tolerance") {
      o.compliance_tolerance = std::atof(value("--compliance-tolerance"));
    } else if (a == "--static") {
      o.static_split = true;
    } else if (a == "--trace") {
      o.trace = value("--trace");
    } else if (a == "--decompose") {
      o.decompose = true;
    } else if (a.rfind("--benchmark_min_time", 0) == 0) {
      o.brief = true;  // the brief CI run: one seed of hexapod-100mm, the model as given
    } else {
      std::fprintf(stderr,
                   "closed_loop_benchmark: unknown argument '%s'\nusage: closed_loop_benchmark [--scenario FILE]... "
                   "[--seeds N] [--first-seed S] [--machine FILE] [--deadband M] [--integral-gain K] [--decompose] "
                   "[--seed S] [--case NAME]... [--per-seed] [--trace FILE] [--static] [--compliance-tolerance T]\n",
                   a.c_str());
      return 2;
    }
  }
  if (o.brief) {
    o.scenarios = {dir + "hexapod-100mm.yaml"};
    o.seeds = 1;
    o.decompose = false;
  }
  if (o.scenarios.empty()) o.scenarios = {dir + "hexapod-100mm.yaml", dir + "hexapod-contour.yaml"};
  if (o.seeds < 1) {
    std::fprintf(stderr, "closed_loop_benchmark: --seeds must be >= 1\n");
    return 2;
  }
  try {
    if (o.static_split) return staticSplit(o);
    if (!o.trace.empty()) return trace(o);
    return o.decompose ? decompose(o) : sweep(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "closed_loop_benchmark: %s\n", e.what());
    return 2;
  }
}
