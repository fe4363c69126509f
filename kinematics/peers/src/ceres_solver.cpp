// Ceres Solver 2.1 on the six length residuals r_k = |R P_k + p - B_k| - l_k, set up as the
// Ceres documentation recommends for a small dense least-squares problem: Levenberg-Marquardt
// trust region, DENSE_QR linear solver, one thread, silent logging.
//
// Parameters: one block xi = (rho [m], phi [rad]) in R^6, the tangent increment about the
// seed in the project's one right-perturbation convention (kinematics/pose.hpp `retract`):
//   T(xi) = T_seed * Exp(xi),  R = R_seed Exp_SO3(phi),  p = p_seed + R_seed rho,
// evaluated through the Lie-group core (hexapose::lie, on doubles and on Ceres Jets alike).
// A minimal six-parameter state needs no manifold: the Jacobian is the square 6 x 6 one of
// the lengths, not a 6 x 7 quaternion Jacobian projected by QuaternionManifold's
// plus-Jacobian; and the seed pose is a constant of the residual, never a Jet. The chart is
// valid for |phi| < pi, far beyond every scenario's distance from its seed (cold: 15 deg).
// The Problem is built once; solve() sets the seed, zeroes xi and calls ceres::Solve again.
//
// Tolerances: the problem has zero residual at the solution, so Ceres' relative cost test
// (function_tolerance) never fires before stagnation; the solve ends on parameter_tolerance
// (|dxi| <= tol (|xi| + tol)) or gradient_tolerance. Ceres does not take the step that passes
// the parameter test, so the returned pose is off by about that step. kParameterTolerance is
// the loosest power of ten that reaches 1e-9 m / 1e-9 rad on every tracking, cold and imu
// case (measured with fk-bench: 1e-8 leaves 73 cold failures). The test is relative to |xi|,
// which is ~1e-3 in tracking, so it is tighter there than it was relative to |(p, q)| ~ 1.3:
// tracking and imu take one more step than with the quaternion (4 against 3) and end ~1e-14
// from the truth instead of ~1e-10 (README).
#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/sized_cost_function.h>
#include <ceres/solver.h>

#include <cmath>

#include "factories.hpp"
#include "hexapose/lie/se3.hpp"

namespace hexapose::fk_peers::detail {
namespace {

constexpr double kParameterTolerance = 1e-9;

// Shared data of the residual: the geometry, the seed and the lengths of the current solve.
struct LengthData {
  const Geometry* g = nullptr;
  Pose T_b_p_seed;
  StrutLengths lengths = StrutLengths::Zero();
};

// T_b_p(xi) = T_b_p_seed * Exp(xi), Exp the decoupled SO(3) x R^3 exponential of `retract`.
// J_R_phi (optional): the right Jacobian Jr(phi) of the attitude.
template <typename S>
lie::SE3<S> platformPose(const LengthData& data, const S* xi, lie::Matrix3<S>* J_R_phi = nullptr) {
  const lie::Vector3<S> rho(xi[0], xi[1], xi[2]);
  const lie::Vector3<S> phi(xi[3], xi[4], xi[5]);
  const lie::SE3<S> T_seed_p{lie::expSO3<S>(phi, J_R_phi), rho};
  const lie::SE3<S> T_b_seed{data.T_b_p_seed.R.cast<S>(), data.T_b_p_seed.p.cast<S>()};
  return T_b_seed * T_seed_p;
}

// Analytic derivatives. With s_k = T(xi) P_k - B_k and n_k = s_k / |s_k|,
//   d s_k / d rho = R_seed,   d s_k / d phi = -R hat(P_k) Jr(phi)
// (from Exp(phi + d) = Exp(phi) Exp(Jr(phi) d), lie/so3.hpp), so
//   d r_k / d xi = [ n_k^T R_seed ,  -(n_k^T R) hat(P_k) Jr(phi) ].
class AnalyticLengthCost final : public ceres::SizedCostFunction<6, 6> {
 public:
  explicit AnalyticLengthCost(const LengthData* data) : data_(data) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const bool want_J = jacobians != nullptr && jacobians[0] != nullptr;
    Mat3 J_R_phi;
    const lie::SE3<double> T_b_p = platformPose<double>(*data_, parameters[0], want_J ? &J_R_phi : nullptr);
    const Geometry& g = *data_->g;
    for (int k = 0; k < 6; ++k) {
      const Vec3 P_p = g.P_p.col(k);
      const Vec3 s_b = T_b_p.act(P_p) - g.B_b.col(k);
      const double l = s_b.norm();
      residuals[k] = l - data_->lengths[k];
      if (!want_J) continue;
      const Vec3 n_b = s_b / l;
      const Vec3 d_rho = data_->T_b_p_seed.R.transpose() * n_b;
      const Vec3 d_phi = -(J_R_phi.transpose() * (hat(P_p).transpose() * (T_b_p.R.transpose() * n_b)));
      double* row = jacobians[0] + 6 * k;
      for (int j = 0; j < 3; ++j) {
        row[j] = d_rho[j];
        row[3 + j] = d_phi[j];
      }
    }
    return std::isfinite(residuals[0] + residuals[1] + residuals[2] + residuals[3] + residuals[4] + residuals[5]);
  }

 private:
  const LengthData* data_;
};

// The same residual for AutoDiffCostFunction: the same platformPose, on Jets.
struct AutodiffLengthResidual {
  explicit AutodiffLengthResidual(const LengthData* data) : data_(data) {}
  template <typename T>
  bool operator()(const T* xi, T* residuals) const {
    const lie::SE3<T> T_b_p = platformPose<T>(*data_, xi);
    const Geometry& g = *data_->g;
    for (int k = 0; k < 6; ++k) {
      const lie::Vector3<T> s_b = T_b_p.act(g.P_p.col(k).cast<T>()) - g.B_b.col(k).cast<T>();
      residuals[k] = s_b.norm() - data_->lengths[k];
    }
    return true;
  }
  const LengthData* data_;
};

class CeresFk final : public FkSolver {
 public:
  CeresFk(const Geometry& g, bool autodiff) : g_(g), autodiff_(autodiff) {
    data_.g = &g_;
    ceres::CostFunction* cost = nullptr;
    if (autodiff) {
      cost = new ceres::AutoDiffCostFunction<AutodiffLengthResidual, 6, 6>(new AutodiffLengthResidual(&data_));
    } else {
      cost = new AnalyticLengthCost(&data_);
    }
    problem_.AddResidualBlock(cost, nullptr, xi_);
    options_.minimizer_type = ceres::TRUST_REGION;
    options_.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    options_.linear_solver_type = ceres::DENSE_QR;
    options_.num_threads = 1;
    options_.logging_type = ceres::SILENT;
    options_.minimizer_progress_to_stdout = false;
    options_.max_num_iterations = 50;
    options_.function_tolerance = 1e-16;
    options_.gradient_tolerance = 1e-16;
    options_.parameter_tolerance = kParameterTolerance;
  }
  const char* name() const override { return autodiff_ ? "ceres-autodiff" : "ceres-analytic"; }

  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult out;
    if (rejectNonFiniteInput(lengths, seed, &out)) return out;
    data_.lengths = lengths;
    data_.T_b_p_seed = seed;
    for (double& x : xi_) x = 0.0;
    ceres::Solve(options_, &problem_, &summary_);
    const lie::SE3<double> T_b_p = platformPose<double>(data_, xi_);
    out.T_b_p = Pose{T_b_p.R, T_b_p.p};
    out.iterations = summary_.num_successful_steps + summary_.num_unsuccessful_steps;
    switch (summary_.termination_type) {
      case ceres::CONVERGENCE:
        out.status = SolveStatus::Converged;
        out.detail = "CONVERGENCE";
        break;
      case ceres::NO_CONVERGENCE:
        out.status = SolveStatus::MaxIterations;
        out.detail = "NO_CONVERGENCE";
        break;
      case ceres::USER_SUCCESS:
        out.status = SolveStatus::Converged;
        out.detail = "USER_SUCCESS";
        break;
      default:
        out.status = out.T_b_p.allFinite() ? SolveStatus::Failed : SolveStatus::NonFinite;
        out.detail = "FAILURE";
        break;
    }
    return out;
  }

 private:
  Geometry g_;
  bool autodiff_;
  LengthData data_;
  double xi_[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // (rho [m], phi [rad]) about data_.T_b_p_seed
  ceres::Problem problem_;
  ceres::Solver::Options options_;
  ceres::Solver::Summary summary_;
};

}  // namespace

std::unique_ptr<FkSolver> makeCeres(const Geometry& geometry, bool autodiff) {
  return std::make_unique<CeresFk>(geometry, autodiff);
}

}  // namespace hexapose::fk_peers::detail
