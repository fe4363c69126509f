// The identification's model against the plant it is used on (issue 9: the compliance bias),
// term by term on exact data: the commanded motion the residuals take from the commanded
// lengths (differences and interpolation), and the strut flex of the load model against the
// simulator's strut deflection.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../../commission/src/residuals.hpp"
#include "commission_helpers.hpp"
#include "hexapose/commission/simulated.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/kinematics/inverse.hpp"

using namespace hexapose;

namespace {

/// A smooth commanded motion: a circle at constant speed (1.8 m/s^2 centripetal) with a 2 Hz
/// tilt about a skew axis, after its ramp (from `kSmoothFrom` s on: no jump in any derivative).
constexpr double kSmoothFrom = 0.5 + 0.3 + 0.05;
sim::HexapodScenario smoothScenario() {
  sim::HexapodScenario s;
  s.rest_before = 0.5;
  sim::TcpMove circle;
  circle.kind = sim::MoveKind::Circle;
  circle.position = (s.geometry.T_b_p_home * Pose{Mat3::Identity(), s.geometry.p_p_tcp}).p;
  circle.circle = {0.05, 0.3, 1.5, 0.3, Vec3(1.0, 0.5, 0.3).normalized(), 0.02, 2.0};
  s.moves.push_back(circle);
  return s;
}

/// The commanded motion by a fine central difference of the trajectory (h = 0.1 ms: its
/// truncation error far below, its rounding error about 2e-8 m/s^2).
commission::detail::CommandedMotion reference(const sim::CommandedTrajectory& traj, double t) {
  const double h = 1e-4;
  std::vector<Pose> T;
  for (int j = -2; j <= 2; ++j) T.push_back(traj.platformPose(t + j * h));
  return commission::detail::commandedMotion(T, 2, h);
}

}  // namespace

// The differences of prepare() are fourth order and the interpolation between samples cubic:
// a second-order difference (and a line between samples) errs by O(dt^2 x''), which the IMU
// residuals integrate twice into a flex-shaped deviation (the compliance bias this fixed).
TEST(PlantModel, CommandedMotionIsFourthOrder) {
  const sim::HexapodScenario s = smoothScenario();
  const sim::CommandedTrajectory traj(s);
  const double dt = 1.0 / s.sample_rate_hz;
  const size_t n = static_cast<size_t>(std::floor(traj.duration() / dt)) + 1;
  std::vector<Pose> T(n);
  for (size_t i = 0; i < n; ++i) T[i] = traj.platformPose(static_cast<double>(i) * dt);
  std::vector<commission::detail::Sample> samples(n);
  double err_a = 0.0, err_w = 0.0, err_dw = 0.0, err_a2 = 0.0, peak_a = 0.0;
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) {
    const commission::detail::CommandedMotion c = commission::detail::commandedMotion(T, i, dt);
    samples[i].f_c = c.a_b;  // the acceleration in b stands in for the specific force here
    samples[i].w_c = c.w_p;
    samples[i].dw_c = c.dw_p;
    if (static_cast<double>(i) * dt < kSmoothFrom || i + 2 >= n) continue;
    const commission::detail::CommandedMotion ref = reference(traj, static_cast<double>(i) * dt);
    const Vec3 a2 = (T[i - 1].p - 2.0 * T[i].p + T[i + 1].p) / (dt * dt);
    err_a += (c.a_b - ref.a_b).squaredNorm();
    err_w += (c.w_p - ref.w_p).squaredNorm();
    err_dw += (c.dw_p - ref.dw_p).squaredNorm();
    err_a2 += (a2 - ref.a_b).squaredNorm();
    peak_a = std::max(peak_a, ref.a_b.norm());
    ++m;
  }
  for (double* e : {&err_a, &err_w, &err_dw, &err_a2}) *e = std::sqrt(*e / static_cast<double>(m));
  std::printf("peak |a| %.2f m/s^2; RMS error: a %.2e (second order %.2e) m/s^2, w %.2e rad/s, dw %.2e rad/s^2\n",
              peak_a, err_a, err_a2, err_w, err_dw);
  EXPECT_GT(peak_a, 1.0);
  EXPECT_LT(err_a, 5e-7);
  EXPECT_GT(err_a2, 10.0 * err_a);  // what the second-order difference made of it
  EXPECT_LT(err_w, 1e-9);
  EXPECT_LT(err_dw, 1e-6);
  // Between the samples (the IMU's lagged instants): cubic, not linear.
  double err_mid = 0.0, err_line = 0.0;
  m = 0;
  for (size_t i = static_cast<size_t>(kSmoothFrom / dt); i + 4 < n; i += 3, ++m) {
    const double te = (static_cast<double>(i) + 0.35) * dt;
    Vec3 f, w, dw;
    commission::detail::commandedMotionAt(samples.data(), n, 0.0, dt, te, false, &f, &w, &dw);
    const Vec3 ref = reference(traj, te).a_b;
    err_mid += (f - ref).squaredNorm();
    err_line += (0.65 * samples[i].f_c + 0.35 * samples[i + 1].f_c - ref).squaredNorm();
  }
  err_mid = std::sqrt(err_mid / static_cast<double>(m));
  err_line = std::sqrt(err_line / static_cast<double>(m));
  std::printf("between the samples: RMS error %.2e m/s^2 (a line: %.2e)\n", err_mid, err_line);
  EXPECT_LT(err_mid, 5e-7);
  EXPECT_GT(err_line, 10.0 * err_mid);
}

namespace {

/// A 6 s excitation of a machine unlike its drawing (mass, inertia, CoM, per-strut stiffness
/// and damping) with exact encoders (no play, 10 nm counts): the plant tests' record.
sim::HexapodScenario exactMachine() {
  sim::HexapodScenario s = hexapose::testing::excitationScenario(6);
  s.as_built.platform_mass = 61.8;
  s.as_built.platform_inertia = Vec3(2.12, 1.93, 3.61);
  s.as_built.p_p_cg = Vec3(0.018, -0.024, 0.035);
  s.as_built.stiffness_factor << 1.14, 0.87, 1.06, 0.92, 1.18, 0.83;
  s.as_built.damping_factor << 1.10, 0.90, 1.25, 0.80, 1.00, 1.15;
  s.encoder = {1e-8, 0.0};
  return s;
}

}  // namespace

// The flex model the encoder residual uses (machine_model.hpp's load with the commanded
// angular acceleration, EncoderResidual) against the plant's strut deflection l_m - l, with
// the true machine, exact encoders (no play, 10 nm counts) and the exact IMU: the compliance
// comes out within 0.3 % and what the model leaves out stays below 50 nm RMS per strut.
TEST(PlantModel, FlexModelMatchesThePlant) {
  const sim::HexapodScenario s = exactMachine();
  std::string why;
  ASSERT_TRUE(s.isValid(&why)) << why;
  const sim::HexapodRunResult run = sim::runHexapod(s, 3, 0);
  ASSERT_TRUE(run.summary.ok()) << run.summary.message;
  const fusion::MachineModel truth = commission::trueMachineModel(s, run.time_since_power_on);
  const size_t n = run.t.size();
  const double dt = 1.0 / s.sample_rate_hz;
  const Mat3 R_p_i = s.geometry.T_p_i.R;
  const Vec3 r_i = s.geometry.T_p_i.p;
  std::vector<Vec3> w(n);
  for (size_t i = 0; i < n; ++i) w[i] = R_p_i * run.imu_exact[i].w_i;
  std::vector<Vec6> deflection(n), flex(n);
  for (size_t i = 2; i + 2 < n; ++i) {
    const Vec3 dw = (w[i - 2] - 8.0 * w[i - 1] + 8.0 * w[i + 1] - w[i + 2]) / (12.0 * dt);
    const Vec3 f_p = R_p_i * run.imu_exact[i].f_i - dw.cross(r_i) - w[i].cross(w[i].cross(r_i));
    const commission::detail::CommandedMotion c = commission::detail::commandedMotion(run.T_b_p_commanded, i, dt);
    Mat66 J;
    inverseKinematics(s.geometry, run.T_b_p_commanded[i], nullptr, &J);
    StrutLengths sag;
    fusion::sagFeedForward(truth.sag, run.T_b_p_commanded[i], J, run.g_b, &sag);
    deflection[i] = run.encoders[i] + sag - run.lengths[i];
    const fusion::PlatformLoad load = fusion::platformLoadFromImu(f_p, w[i], c.dw_p, Vec3::Zero(), truth.flex.p_p_cg);
    fusion::strutFlex(truth.flex, J, load, &flex[i]);
  }
  for (int k = 0; k < 6; ++k) {
    // deflection = a flex - tau d/dt flex + offset, by least squares
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (size_t i = 3; i + 3 < n; ++i) {
      const Eigen::Vector3d x(flex[i][k], (flex[i + 1][k] - flex[i - 1][k]) / (2.0 * dt), 1.0);
      A += x * x.transpose();
      b += x * deflection[i][k];
    }
    const Eigen::Vector3d p = A.ldlt().solve(b);
    double misfit = 0.0, signal = 0.0;
    const double tau = truth.flex.damping_time[k];
    for (size_t i = 3; i + 3 < n; ++i) {
      const double model = flex[i][k] - tau * (flex[i + 1][k] - flex[i - 1][k]) / (2.0 * dt);
      misfit += std::pow(deflection[i][k] - model, 2);
      signal += std::pow(deflection[i][k], 2);
    }
    misfit = std::sqrt(misfit / static_cast<double>(n - 6));
    signal = std::sqrt(signal / static_cast<double>(n - 6));
    std::printf(
        "strut %d: deflection %.2f um RMS = %.5f x flex, damping %.1f us (true %.1f); model misfit %.1f nm RMS\n",
        k + 1, signal * 1e6, p[0], -p[1] * 1e6, tau * 1e6, misfit * 1e9);
    EXPECT_NEAR(p[0], 1.0, 3e-3) << "strut " << k + 1;
    EXPECT_LT(misfit, 50e-9) << "strut " << k + 1;
  }
}

// The identification on the plant's error-free data (exact IMU, 10 nm encoders without play):
// with the deviation's angular acceleration phi'' in the flex load
// (IdentifyOptions::load_angular_acceleration, what simulateCommissioning's exact path and
// optionsFor for a low-noise gyro choose) the compliance and the centre of mass come back;
// without it (the control: the load the MEMS fit uses) the omitted flex of the rotational
// ringing biases them (on the 60 s commissioning, seed 4001, with the plant's IMU replaced by
// the model's own prediction along the true deviation and unquantised encoders: compliance
// -0.06 to -1.0 % without, -0.09 to -0.17 % with, CoM z -3.2 mm against -0.44 mm).
// Slow (Release only): 5 s there, about 2 min under the sanitizers.
TEST(PlantModel, ExactDataIdentifiesComplianceWithTheAngularAccelerationSlow) {
  const sim::HexapodScenario s = exactMachine();
  std::string why;
  ASSERT_TRUE(s.isValid(&why)) << why;
  commission::CommissioningSetup u;
  ASSERT_TRUE(commission::simulateCommissioning(s, 3, true, &u, &why)) << why;
  EXPECT_TRUE(u.options.load_angular_acceleration);
  double worst[2] = {0.0, 0.0}, cg_error[2] = {0.0, 0.0};
  for (int with : {1, 0}) {
    commission::IdentifyOptions o = u.options;
    o.load_angular_acceleration = with == 1;
    const commission::IdentifyResult r = commission::identifyMachine(u.record, u.prior, o);
    ASSERT_TRUE(r.usable()) << r.message;
    for (int k = 0; k < 6; ++k) {
      const double truth = u.truth->flex.mass_over_stiffness[k];
      worst[with] = std::max(worst[with], std::abs(r.model.flex.mass_over_stiffness[k] / truth - 1.0));
    }
    cg_error[with] = (r.model.flex.p_p_cg - u.truth->flex.p_p_cg).norm();
    std::printf("phi'' in the load %s: compliance worst %.3f %%, CoM error %.2f mm, %d iterations\n",
                with ? "yes" : "no", 100.0 * worst[with], 1e3 * cg_error[with], r.iterations);
  }
  // Measured (this 6 s record, 24 and 32 iterations): compliance worst 1.65 % with, 3.20 %
  // without; CoM 4.9 mm with, 20.3 mm without.
  EXPECT_LT(worst[1], 0.025);
  EXPECT_LT(cg_error[1], 0.008);
  EXPECT_GT(cg_error[0], 0.015);
  EXPECT_GT(worst[0], 1.5 * worst[1]);
}

// The encoder's quantisation error is one for all the samples that read the same count while
// the motor stands (IdentifyOptions::weigh_encoder_runs): weighed as one reading instead of
// independent ones, the rests' deterministic rounding error no longer pins the play. Exact IMU,
// the plant's 1 um encoders with the machine-tool's play.
// Slow (Release only): 2 s there, about 1 min under the sanitizers.
TEST(PlantModel, IdenticalReadingsWeighAsOneSlow) {
  sim::HexapodScenario s = hexapose::testing::excitationScenario(6);
  s.as_built.backlash = Vec6(3.2e-6, 6.5e-6, 2.4e-6, 7.6e-6, 4.8e-6, 5.5e-6);
  std::string why;
  ASSERT_TRUE(s.isValid(&why)) << why;
  commission::CommissioningSetup u;
  ASSERT_TRUE(commission::simulateCommissioning(s, 3, true, &u, &why)) << why;
  double worst[2] = {0.0, 0.0};
  for (int one : {1, 0}) {
    commission::IdentifyOptions o = u.options;
    o.weigh_encoder_runs = one == 1;
    const commission::IdentifyResult r = commission::identifyMachine(u.record, u.prior, o);
    ASSERT_TRUE(r.usable()) << r.message;
    for (int k = 0; k < 6; ++k) worst[one] = std::max(worst[one], std::abs(r.model.backlash[k] - u.truth->backlash[k]));
    std::printf("identical readings weigh as %s: backlash worst error %.3f um\n", one ? "one" : "each",
                1e6 * worst[one]);
  }
  EXPECT_LT(worst[1], worst[0]);
}
