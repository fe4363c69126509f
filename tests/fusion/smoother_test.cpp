// The RTS smoother over the per-strut filter (fusion/strut_smoother.hpp, issues 8 and 15):
// exact on a linear-Gaussian model (against batch least squares), better than the filter on
// the simulated hexapod, windowed equal to whole-record, spilled equal to in-memory.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>

#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/strut_smoother.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "nominal_options.hpp"

namespace hexapose {
namespace {
using namespace fusion::strut_ekf;

const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";

// --- linear-Gaussian case: one axis, constant velocity, position measured -----------------
// x_k = (p, v), x_{k+1} = F x_k + w (Q full rank), z_k = p_k + n. The Kalman filter's prior,
// posterior and transition go into SmootherSteps (every other state has zero variance); the
// smoothed positions must equal the minimiser of the batch least-squares cost
//   |x_0 - m0|^2_P0 + sum |x_{k+1} - F x_k|^2_Q + sum |z_k - p_k|^2_r.
TEST(StrutSmoother, LinearGaussianEqualsBatchLeastSquares) {
  const int n = 60;
  const double dt = 0.01, r = 1e-6, q = 1e-4;
  Eigen::Matrix2d F;
  F << 1, dt, 0, 1;
  Eigen::Matrix2d Q;
  Q << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  const Eigen::Matrix2d P0 = Eigen::Vector2d(1e-4, 1e-2).asDiagonal();
  const Eigen::Vector2d m0(0.01, 0.2);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::vector<double> z(n);
  Eigen::Vector2d truth = m0;
  for (int k = 0; k < n; ++k) {
    if (k > 0) truth = F * truth + Eigen::LLT<Eigen::Matrix2d>(Q).matrixL() * Eigen::Vector2d(normal(rng), normal(rng));
    z[k] = truth[0] + std::sqrt(r) * normal(rng);
  }

  // filter, recorded as SmootherSteps (position kPos, velocity kVel of axis x)
  const int ip = kPos, iv = kVel;
  auto embed = [&](const Eigen::Matrix2d& M) {
    fusion::MatS S = fusion::MatS::Zero();
    S(ip, ip) = M(0, 0), S(ip, iv) = M(0, 1), S(iv, ip) = M(1, 0), S(iv, iv) = M(1, 1);
    return S;
  };
  auto state = [&](const Eigen::Vector2d& x, double t) {
    fusion::StrutFilterState s;
    s.nav.t = t;
    s.nav.p_b_i.x() = x[0];
    s.nav.v_b_i.x() = x[1];
    return s;
  };
  Geometry g = defaultMachineToolGeometry();
  g.T_p_i = Pose{};  // the smoothed platform pose is then the IMU state itself
  fusion::SmootherOptions options;
  options.max_window_s = 0.0;  // whole record
  fusion::WindowedRtsSmoother smoother(g, options);
  std::vector<double> smoothed;
  smoother.setSink([&](double, const Pose& T) { smoothed.push_back(T.p.x()); });
  Eigen::Vector2d x = m0;
  Eigen::Matrix2d P = P0;
  fusion::MatS Phi = fusion::MatS::Identity();
  Phi(ip, iv) = dt;
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      x = F * x;
      P = F * P * F.transpose() + Q;
    }
    fusion::SmootherStep s;
    s.t = k * dt;
    s.x_prior = state(x, s.t);
    s.P_prior = embed(P);
    s.Phi = Phi;
    s.chain_break = k == 0;
    const Eigen::Vector2d K = P.col(0) / (P(0, 0) + r);
    x += K * (z[k] - x[0]);
    P -= K * P.row(0);
    s.x_post = state(x, s.t);
    s.P_post = embed(P);
    smoother.push(s);
  }
  smoother.finish();
  ASSERT_EQ(static_cast<int>(smoothed.size()), n);

  // batch: the normal equations of the cost above over the 2n unknowns
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * n);
  const Eigen::Matrix2d P0i = P0.inverse(), Qi = Q.inverse();
  A.block<2, 2>(0, 0) += P0i;
  b.segment<2>(0) += P0i * m0;
  for (int k = 0; k + 1 < n; ++k) {
    Eigen::Matrix<double, 2, 4> E;  // x_{k+1} - F x_k = E [x_k; x_{k+1}]
    E << -F, Eigen::Matrix2d::Identity();
    A.block<4, 4>(2 * k, 2 * k) += E.transpose() * Qi * E;
  }
  for (int k = 0; k < n; ++k) {
    A(2 * k, 2 * k) += 1.0 / r;
    b[2 * k] += z[k] / r;
  }
  const Eigen::VectorXd xs = A.ldlt().solve(b);
  double worst = 0.0;
  for (int k = 0; k < n; ++k) worst = std::max(worst, std::abs(smoothed[k] - xs[2 * k]));
  EXPECT_LT(worst, 1e-10) << "smoothed position against batch least squares [m]";
  // and smoothing did something: the filter's last-but-many estimate differs from it
  EXPECT_EQ(smoother.summary().smoothed, n - 1);
}

// A 1-D constant-velocity Kalman filter (states kPos, kVel; velocity random walk q, position
// measured with variance r) run on the positions truth(k) as SmootherSteps; every other state
// has zero variance.
std::vector<fusion::SmootherStep> linearFilterSteps(int n, double dt, double q, double r, std::mt19937* rng,
                                                    const std::function<double(int)>& truth) {
  std::normal_distribution<double> normal;
  std::vector<fusion::SmootherStep> steps(n);
  double p = 0.0, v = 0.0;
  Eigen::Matrix2d P = Eigen::Vector2d(1e-8, 1e-4).asDiagonal();
  for (int k = 0; k < n; ++k) {
    fusion::SmootherStep& s = steps[k];
    s.t = k * dt;
    s.Phi.setIdentity();
    s.Phi(kPos, kVel) = dt;
    s.P_prior.setZero();
    s.P_post.setZero();
    if (k > 0) {
      p += v * dt;
      Eigen::Matrix2d F;
      F << 1, dt, 0, 1;
      P = F * P * F.transpose();
      P(1, 1) += q * dt;
    }
    s.x_prior.nav.t = s.x_post.nav.t = s.t;
    s.x_prior.nav.p_b_i.x() = p, s.x_prior.nav.v_b_i.x() = v;
    s.P_prior(kPos, kPos) = P(0, 0), s.P_prior(kPos, kVel) = s.P_prior(kVel, kPos) = P(0, 1);
    s.P_prior(kVel, kVel) = P(1, 1);
    const double innovation = truth(k) + std::sqrt(r) * normal(*rng) - p;
    const Eigen::Vector2d K = P.col(0) / (P(0, 0) + r);
    p += K[0] * innovation, v += K[1] * innovation;
    P -= K * P.row(0);
    s.x_post.nav.p_b_i.x() = p, s.x_post.nav.v_b_i.x() = v;
    s.P_post(kPos, kPos) = P(0, 0), s.P_post(kPos, kVel) = s.P_post(kVel, kPos) = P(0, 1);
    s.P_post(kVel, kVel) = P(1, 1);
  }
  return steps;
}

// The same model over 1.2 s at 1 kHz with the velocity walking: windowed and spilled (every
// window beyond 37 records goes to the file) give bit-identical poses to in-memory windows.
// Fast, so that the sanitizer pass covers the spill file (the hexapod tests below are *Slow*).
TEST(StrutSmoother, SpilledWindowsEqualInMemoryOnesOnALinearModel) {
  const int n = 1200;
  const double dt = 1e-3, r = 1e-10, q = 1e-2;
  Geometry g = defaultMachineToolGeometry();
  g.T_p_i = Pose{};
  std::mt19937 rng(3), walk(4);
  std::normal_distribution<double> normal;
  double pt = 0.0, vt = 0.0;  // the truth: a velocity random walk
  const std::vector<fusion::SmootherStep> steps = linearFilterSteps(n, dt, q, r, &rng, [&](int k) {
    if (k > 0) vt += std::sqrt(q * dt) * normal(walk), pt += vt * dt;
    return pt;
  });
  auto run = [&](std::size_t memory_records, double max_window_s) {
    fusion::SmootherOptions o;
    o.max_window_s = max_window_s;
    o.min_window_s = 0.0;
    o.overlap_s = 0.1;
    o.memory_records = memory_records;
    fusion::WindowedRtsSmoother smoother(g, o);
    std::vector<double> x;
    smoother.setSink([&](double, const Pose& T) { x.push_back(T.p.x()); });
    for (const auto& s : steps) smoother.push(s);
    smoother.finish();
    EXPECT_EQ(static_cast<int>(x.size()), n);
    return std::make_pair(x, smoother.summary());
  };
  const auto [memory, memory_summary] = run(1 << 20, 0.2);
  const auto [spilled, spilled_summary] = run(37, 0.2);
  const auto [whole, whole_summary] = run(1 << 20, 0.0);
  EXPECT_EQ(memory_summary.spilled_records, 0);
  EXPECT_GT(spilled_summary.spilled_records, n / 2);
  EXPECT_LE(spilled_summary.peak_records_in_memory, 37u);
  EXPECT_GE(memory_summary.windows, 5);
  EXPECT_EQ(spilled, memory);
  // the windows' seams: within 1 % of the whole-record smoother's RMS correction
  double d2 = 0.0, c2 = 0.0;
  for (int k = 0; k < n; ++k) {
    d2 += (memory[k] - whole[k]) * (memory[k] - whole[k]);
    c2 += (whole[k] - steps[k].x_post.nav.p_b_i.x()) * (whole[k] - steps[k].x_post.nav.p_b_i.x());
  }
  EXPECT_LE(std::sqrt(d2), 0.01 * std::sqrt(c2));
  EXPECT_GT(c2, 0.0);
}

// The play operator's shift of a backlash offset inside the dead band (the reading modelled as
// frozen): with the strut's reading in the update (the first motion after a reset), the chain
// breaks there; with the strut left out (a crossing after a reversal) it does not; a re-seed
// (the take-up, its transition row zero) cuts only that row.
TEST(StrutSmoother, ChainBreaksWhereAStrutIsKeptInWhileThePlayShiftsItsOffset) {
  const int n = 200, mid = 120;
  const double dt = 1e-3, r = 1e-12;
  Geometry g = defaultMachineToolGeometry();
  g.T_p_i = Pose{};
  std::mt19937 rng(11);
  std::vector<fusion::SmootherStep> steps =
      linearFilterSteps(n, dt, 1e-2, r, &rng, [](int k) { return 1e-6 * std::sin(0.05 * k); });
  for (fusion::SmootherStep& s : steps) {
    // strut 0's backlash offset: an uncorrelated state, 1 um
    s.P_prior(kBacklash, kBacklash) = s.P_post(kBacklash, kBacklash) = 1e-12;
    s.strut_in.setConstant(true);
  }
  auto run = [&](const std::vector<fusion::SmootherStep>& in) {
    fusion::SmootherOptions o;
    o.max_window_s = 0.0;
    fusion::WindowedRtsSmoother smoother(g, o);
    std::vector<double> x;
    smoother.setSink([&](double, const Pose& T) { x.push_back(T.p.x()); });
    for (const auto& s : in) smoother.push(s);
    smoother.finish();
    EXPECT_EQ(static_cast<int>(x.size()), n);
    return std::make_pair(x, smoother.summary());
  };
  const auto [plain, plain_summary] = run(steps);
  EXPECT_EQ(plain_summary.play_breaks, 0);
  EXPECT_EQ(plain_summary.chain_breaks, 0);
  // the motor travelled 2 um inside strut 0's dead band between mid-1 and mid
  std::vector<fusion::SmootherStep> shifted = steps;
  for (int k = mid; k < n; ++k) {
    shifted[k].x_prior.backlash[0] -= 2e-6;
    shifted[k].x_post.backlash[0] -= 2e-6;
  }
  const auto [kept_in, kept_in_summary] = run(shifted);
  EXPECT_EQ(kept_in_summary.play_breaks, 1);
  EXPECT_EQ(kept_in_summary.chain_breaks, 1);
  EXPECT_EQ(kept_in[mid - 1], steps[mid - 1].x_post.nav.p_b_i.x()) << "the filter's, not smoothed across the shift";
  EXPECT_NE(plain[mid - 1], steps[mid - 1].x_post.nav.p_b_i.x());
  for (int k = mid; k < n; ++k) EXPECT_EQ(kept_in[k], plain[k]) << k;  // after it: the same chain
  // the same shift with strut 0 left out of that update: smoothed across
  shifted[mid].strut_in[0] = false;
  const auto [left_out, left_out_summary] = run(shifted);
  EXPECT_EQ(left_out_summary.play_breaks, 0);
  EXPECT_EQ(left_out_summary.chain_breaks, 0);
  EXPECT_NEAR(left_out[mid - 1], plain[mid - 1], 1e-15);
  // a re-seed (the play taken up: transition row zero) with the strut in: not a break
  shifted[mid].strut_in[0] = true;
  shifted[mid].Phi.row(kBacklash).setZero();
  const auto [reseeded, reseeded_summary] = run(shifted);
  EXPECT_EQ(reseeded_summary.play_breaks, 0);
  EXPECT_EQ(reseeded_summary.chain_breaks, 0);
  EXPECT_NEAR(reseeded[mid - 1], plain[mid - 1], 1e-15);
}

// --- the simulated hexapod (test names with Slow: the sanitizer pass skips them)
// ---------------------------------------------------------------
struct Record {
  sim::HexapodScenario scenario;
  sim::HexapodRunResult run;
  std::vector<fusion::SmootherStep> steps;  ///< of samples 1..n-1
  std::vector<Pose> fused;                  ///< the corrector's published pose, samples 1..n-1
};

/// hexapod-100mm as shipped (2.5 s: rest 0.5 s, the 100 mm move, 1.5 s dwell), seed 2003.
const Record& record() {
  static const Record rec = [] {
    Record r;
    r.scenario = *io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml").hexapod;
    r.run = sim::runHexapod(r.scenario, 2003, 0);
    EXPECT_TRUE(r.run.summary.ok()) << r.run.summary.message;
    fusion::PoseCorrector corrector(r.scenario.geometry, test::nominalOptions(r.scenario, true));
    EXPECT_EQ(corrector.reset(r.run.imu[0], r.run.encoders[0], r.run.T_b_p_commanded[0]), fusion::CorrectorStatus::Ok);
    fusion::CorrectorOutput out;
    for (size_t k = 1; k < r.run.imu.size(); ++k) {
      corrector.step(r.run.imu[k], r.run.encoders[k], r.run.T_b_p_commanded[k], &out);
      r.steps.push_back(fusion::smootherStep(corrector, out));
      r.fused.push_back(out.T_b_p_fused);
    }
    return r;
  }();
  return rec;
}

std::vector<Pose> smooth(const Record& r, const fusion::SmootherOptions& options,
                         fusion::SmootherSummary* summary = nullptr) {
  fusion::WindowedRtsSmoother smoother(r.scenario.geometry, options);
  std::vector<Pose> poses;
  double last_t = -1.0;
  smoother.setSink([&](double t, const Pose& T) {
    EXPECT_GT(t, last_t) << "in time order, once each";
    last_t = t;
    poses.push_back(T);
  });
  for (const auto& s : r.steps) smoother.push(s);
  smoother.finish();
  if (summary != nullptr) *summary = smoother.summary();
  return poses;
}

fusion::ErrorRow row(const Record& r, const std::vector<Pose>& poses) {
  const std::span<const Pose> truth(r.run.T_b_p.data() + 1, r.run.T_b_p.size() - 1);
  return fusion::errorRow(r.scenario.geometry, "x", "x", poses, truth, r.scenario.sample_rate_hz);
}

fusion::SmootherOptions wholeRecord() {
  fusion::SmootherOptions o;
  o.max_window_s = 0.0;
  o.memory_records = 1 << 20;
  return o;
}

/// Windows of at least 1 s (the shipped minimum is 2 s), so that the 2.5 s record has two: the
/// first closes at the rest after the move and is smoothed from 0.5 s beyond it.
fusion::SmootherOptions shortWindows(std::size_t memory_records, double overlap_s = 0.5) {
  fusion::SmootherOptions o;
  o.min_window_s = 1.0;
  o.overlap_s = overlap_s;
  o.memory_records = memory_records;
  return o;
}

// Never worse than the filter, RMS and max, position and rotation, and clearly better in the
// random part (max, hp20). Measured (Release, seed 2003, nominal model): filter 3.583 / 10.142
// um position RMS / max, 11.332 / 27.88 urad rotation; smoother 3.543 / 9.523 um, 11.12 / 26.00
// urad. Before the chain broke at the first crossing of the play (a strut kept in while its
// offset shifts, strut_smoother.hpp) the smoother carried that crossing's fitted readings back
// over the whole rest before the move: 3.822 um RMS, that rest 4.49 um against the filter's 3.20.
// What is left is the nominal model's error against the as-built machine, a static offset at
// every rest that neither the filter nor a smoother over the same model can see: in the rest
// after the move (1.1-2.5 s, 57 % of the record) the smoother has no future to use and equals
// the filter (3.12 um), so issue 8's 0.6x (2.15 um) is out of reach on this record: even zero
// error elsewhere would leave 2.38 um (0.66x). See the README.
TEST(StrutSmootherSlow, BeatsTheFilterOnTheSimulatedHexapod) {
  const Record& r = record();
  fusion::SmootherSummary summary;
  const std::vector<Pose> smoothed = smooth(r, wholeRecord(), &summary);
  ASSERT_EQ(smoothed.size(), r.fused.size());
  const fusion::ErrorRow filter = row(r, r.fused), smoother = row(r, smoothed);
  std::printf("filter   pos RMS %.3f um max %.3f um hp20 %.3f um, rot RMS %.3f urad max %.3f urad\n",
              filter.position_rms * 1e6, filter.position_max * 1e6, filter.position_hp20_rms * 1e6,
              filter.rotation_rms * 1e6, filter.rotation_max * 1e6);
  std::printf(
      "smoother pos RMS %.3f um max %.3f um hp20 %.3f um, rot RMS %.3f urad max %.3f urad (%ld of %ld smoothed, %ld "
      "play breaks)\n",
      smoother.position_rms * 1e6, smoother.position_max * 1e6, smoother.position_hp20_rms * 1e6,
      smoother.rotation_rms * 1e6, smoother.rotation_max * 1e6, summary.smoothed, summary.cycles, summary.play_breaks);
  EXPECT_LE(smoother.position_max, filter.position_max);
  EXPECT_LE(smoother.position_hp20_rms, 0.9 * filter.position_hp20_rms);
  EXPECT_LE(smoother.rotation_rms, filter.rotation_rms);
  EXPECT_LE(smoother.rotation_max, filter.rotation_max);
  EXPECT_LE(smoother.position_rms, filter.position_rms);
  EXPECT_GT(summary.smoothed, summary.cycles * 9 / 10);
  EXPECT_EQ(summary.singular_gains, 0);
  EXPECT_GE(summary.play_breaks, 6) << "the first crossing of each strut's play";
  // the rest before the move (samples at t < 0.5 s): not pulled away by the first crossing
  const size_t rest = 499;
  const std::span<const Pose> truth(r.run.T_b_p.data() + 1, rest);
  const fusion::ErrorRow filter_rest =
      fusion::errorRow(r.scenario.geometry, "f", "f", std::span(r.fused).first(rest), truth, r.scenario.sample_rate_hz);
  const fusion::ErrorRow smoother_rest = fusion::errorRow(
      r.scenario.geometry, "s", "s", std::span(smoothed).first(rest), truth, r.scenario.sample_rate_hz);
  std::printf("rest before the move: filter %.3f um, smoother %.3f um position RMS\n", filter_rest.position_rms * 1e6,
              smoother_rest.position_rms * 1e6);
  EXPECT_LE(smoother_rest.position_rms, 1.02 * filter_rest.position_rms);
}

TEST(StrutSmootherSlow, WindowedEqualsTheWholeRecordWithinOnePercentRms) {
  const Record& r = record();
  fusion::SmootherSummary summary;
  const std::vector<Pose> whole = smooth(r, wholeRecord());
  const std::vector<Pose> windowed = smooth(r, shortWindows(1 << 20), &summary);
  ASSERT_EQ(windowed.size(), whole.size());
  EXPECT_GE(summary.windows, 2);
  EXPECT_GE(summary.windows_at_rest, 1);
  // the difference between the two, as an error row against the whole-record poses
  const fusion::ErrorRow diff =
      fusion::errorRow(r.scenario.geometry, "d", "d", windowed, whole, r.scenario.sample_rate_hz);
  const fusion::ErrorRow err = row(r, whole);
  std::printf("windowed - whole: pos RMS %.4f um (whole's error %.3f um), rot RMS %.4f urad (%.3f), %ld windows\n",
              diff.position_rms * 1e6, err.position_rms * 1e6, diff.rotation_rms * 1e6, err.rotation_rms * 1e6,
              summary.windows);
  // issue 15: the windowed smoother's error within 1 % of the whole-record one's (RMS)
  const fusion::ErrorRow w = row(r, windowed);
  EXPECT_LE(std::abs(w.position_rms - err.position_rms), 0.01 * err.position_rms);
  EXPECT_LE(std::abs(w.rotation_rms - err.rotation_rms), 0.01 * err.rotation_rms);
  // pointwise the seams show more: the bias states carry the future's information back slowly
  EXPECT_LE(diff.position_rms, 0.05 * err.position_rms);
  EXPECT_LE(diff.rotation_rms, 0.05 * err.rotation_rms);
}

TEST(StrutSmootherSlow, SpilledWindowsEqualInMemoryOnes) {
  const Record& r = record();
  fusion::SmootherSummary spilled_summary, memory_summary;
  const std::vector<Pose> memory = smooth(r, shortWindows(1 << 20), &memory_summary);
  const std::vector<Pose> spilled = smooth(r, shortWindows(37), &spilled_summary);
  EXPECT_EQ(memory_summary.spilled_records, 0);
  EXPECT_GT(spilled_summary.spilled_records, static_cast<long>(spilled.size()) / 2);
  EXPECT_LE(spilled_summary.peak_records_in_memory, 37u);
  ASSERT_EQ(spilled.size(), memory.size());
  for (size_t k = 0; k < memory.size(); ++k) {
    ASSERT_EQ(spilled[k].p, memory[k].p) << k;
    ASSERT_EQ(spilled[k].R, memory[k].R) << k;
  }
  // a whole-record window spilled to a named folder: the same poses as in memory
  fusion::SmootherOptions o = wholeRecord();
  o.memory_records = 100;
  o.spill_directory = ::testing::TempDir();
  const std::vector<Pose> whole_spilled = smooth(r, o), whole = smooth(r, wholeRecord());
  ASSERT_EQ(whole_spilled.size(), whole.size());
  for (size_t k = 0; k < whole.size(); ++k) ASSERT_EQ(whole_spilled[k].p, whole[k].p) << k;
}

TEST(StrutSmootherSlow, ChainBreaksAndPassThroughCycles) {
  const Record& r = record();
  fusion::SmootherSummary baseline;
  smooth(r, wholeRecord(), &baseline);
  std::vector<fusion::SmootherStep> steps = r.steps;
  const size_t mid = steps.size() / 2;
  steps[mid].pass_through = true;
  steps[mid].T_b_p_published = Pose{Mat3::Identity(), Vec3(1.0, 2.0, 3.0)};
  fusion::WindowedRtsSmoother smoother(r.scenario.geometry, wholeRecord());
  std::vector<Pose> poses;
  smoother.setSink([&](double, const Pose& T) { poses.push_back(T); });
  for (const auto& s : steps) smoother.push(s);
  smoother.finish();
  ASSERT_EQ(poses.size(), steps.size());
  EXPECT_EQ(poses[mid].p, Vec3(1.0, 2.0, 3.0));  // put out as published
  EXPECT_EQ(smoother.summary().pass_through, baseline.pass_through + 1);
  EXPECT_EQ(smoother.summary().chain_breaks, baseline.chain_breaks + 2);  // into and out of it
  // the cycle before the break is not smoothed: it is the filter's own pose
  const Pose filter_before =
      Pose{steps[mid - 1].x_post.nav.R_b_i, steps[mid - 1].x_post.nav.p_b_i} * r.scenario.geometry.T_p_i.inverse();
  EXPECT_LT((poses[mid - 1].p - filter_before.p).norm(), 1e-15);
  EXPECT_TRUE(poses[mid + 1].allFinite());
}

TEST(StrutSmoother, OptionsAreChecked) {
  fusion::SmootherOptions o;
  std::string why;
  EXPECT_TRUE(o.isValid(&why));
  o.min_window_s = 2.0 * o.max_window_s;
  EXPECT_FALSE(o.isValid(&why));
  EXPECT_NE(why.find("min_window_s"), std::string::npos);
  EXPECT_THROW(fusion::WindowedRtsSmoother(defaultMachineToolGeometry(), o), std::invalid_argument);
  o = {};
  o.spill_directory = "/nonexistent-folder-of-hexapose";
  o.memory_records = 0;
  fusion::WindowedRtsSmoother smoother(defaultMachineToolGeometry(), o);
  fusion::SmootherStep s;
  smoother.push(s);
  s.t = 1e-3;
  try {
    smoother.push(s);
    FAIL() << "expected the spill file to fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-of-hexapose"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hexapose
