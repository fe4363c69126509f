// Ceres Solver 2.1 on the six length residuals r_k = |p + R(q) P_k - B_k| - l_k, set up as
// the Ceres documentation recommends for a small dense least-squares problem:
// Levenberg-Marquardt trust region, DENSE_QR linear solver, one thread, silent logging.
// Parameters: position p [m] (3) and the Hamilton quaternion q = (w, x, y, z) (4) on
// ceres::QuaternionManifold. The Problem is built once; solve() overwrites the parameter
// blocks in place with the seed and calls ceres::Solve again.
//
// Tolerances: the problem has zero residual at the solution, so Ceres' relative cost test
// (function_tolerance) never fires before stagnation; the solve ends on parameter_tolerance
// (|dx| <= tol (|x| + tol), ~1 m scale) or gradient_tolerance. parameter_tolerance = 1e-10
// is the loosest power of ten that reaches 1e-9 m / 1e-9 rad on every tracking, cold and imu
// case (measured with fk-bench, see README).
#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>
#include <ceres/solver.h>

#include <cmath>

#include "factories.hpp"

namespace hexapose::fk_peers::detail {
namespace {

// Shared data of the residual: the geometry and the lengths of the current solve.
struct LengthData {
  const Geometry* g = nullptr;
  StrutLengths lengths = StrutLengths::Zero();
};

// Analytic derivatives. For a unit q = (w, u), R(q) v = v + 2w (u x v) + 2 u x (u x v), so
//   d(Rv)/dw = 2 (u x v),   d(Rv)/du = -2w [v]x + 2 ((u.v) I + u v^T - 2 v u^T);
// the radial part of this ambient Jacobian is removed by the manifold's plus-Jacobian.
class AnalyticLengthCost final : public ceres::SizedCostFunction<6, 3, 4> {
 public:
  explicit AnalyticLengthCost(const LengthData* data) : data_(data) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Vec3> p(parameters[0]);
    const double* q = parameters[1];
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double w = q[0] / qn;
    const Vec3 u = Vec3(q[1], q[2], q[3]) / qn;
    const Mat3 R = Eigen::Quaterniond(w, u.x(), u.y(), u.z()).toRotationMatrix();
    const Geometry& g = *data_->g;
    for (int k = 0; k < 6; ++k) {
      const Vec3 v = g.P_p.col(k);
      const Vec3 s = R * v + p - g.B_b.col(k);
      const double l = s.norm();
      residuals[k] = l - data_->lengths[k];
      if (jacobians == nullptr) continue;
      const Vec3 n = s / l;
      if (jacobians[0] != nullptr) {
        for (int j = 0; j < 3; ++j) jacobians[0][3 * k + j] = n[j];
      }
      if (jacobians[1] != nullptr) {
        const Vec3 d_w = 2.0 * u.cross(v);
        const Mat3 d_u =
            -2.0 * w * hat(v) + 2.0 * (u.dot(v) * Mat3::Identity() + u * v.transpose() - 2.0 * v * u.transpose());
        jacobians[1][4 * k + 0] = n.dot(d_w);
        const Vec3 row = d_u.transpose() * n;
        for (int j = 0; j < 3; ++j) jacobians[1][4 * k + 1 + j] = row[j];
      }
    }
    return std::isfinite(residuals[0] + residuals[1] + residuals[2] + residuals[3] + residuals[4] + residuals[5]);
  }

 private:
  const LengthData* data_;
};

// The same residual for AutoDiffCostFunction.
struct AutodiffLengthResidual {
  explicit AutodiffLengthResidual(const LengthData* data) : data_(data) {}
  template <typename T>
  bool operator()(const T* p, const T* q, T* residuals) const {
    const Geometry& g = *data_->g;
    for (int k = 0; k < 6; ++k) {
      const T v[3] = {T(g.P_p(0, k)), T(g.P_p(1, k)), T(g.P_p(2, k))};
      T c[3];
      ceres::QuaternionRotatePoint(q, v, c);
      const T sx = c[0] + p[0] - g.B_b(0, k);
      const T sy = c[1] + p[1] - g.B_b(1, k);
      const T sz = c[2] + p[2] - g.B_b(2, k);
      using std::sqrt;
      residuals[k] = sqrt(sx * sx + sy * sy + sz * sz) - data_->lengths[k];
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
      cost = new ceres::AutoDiffCostFunction<AutodiffLengthResidual, 6, 3, 4>(new AutodiffLengthResidual(&data_));
    } else {
      cost = new AnalyticLengthCost(&data_);
    }
    problem_.AddResidualBlock(cost, nullptr, p_, q_);
    problem_.SetManifold(q_, new ceres::QuaternionManifold);
    options_.minimizer_type = ceres::TRUST_REGION;
    options_.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    options_.linear_solver_type = ceres::DENSE_QR;
    options_.num_threads = 1;
    options_.logging_type = ceres::SILENT;
    options_.minimizer_progress_to_stdout = false;
    options_.max_num_iterations = 50;
    options_.function_tolerance = 1e-16;
    options_.gradient_tolerance = 1e-16;
    options_.parameter_tolerance = 1e-10;
  }
  const char* name() const override { return autodiff_ ? "ceres-autodiff" : "ceres-analytic"; }

  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult out;
    data_.lengths = lengths;
    const Eigen::Quaterniond q0 = seed.quaternion();
    p_[0] = seed.p.x();
    p_[1] = seed.p.y();
    p_[2] = seed.p.z();
    q_[0] = q0.w();
    q_[1] = q0.x();
    q_[2] = q0.y();
    q_[3] = q0.z();
    if (!lengths.allFinite() || !seed.allFinite()) {
      out.T_b_p = seed;
      out.status = SolveStatus::NonFinite;
      out.detail = "non_finite_input";
      return out;
    }
    ceres::Solve(options_, &problem_, &summary_);
    out.T_b_p = Pose::fromQuaternion(Eigen::Quaterniond(q_[0], q_[1], q_[2], q_[3]), Vec3(p_[0], p_[1], p_[2]));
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
  double p_[3] = {0.0, 0.0, 0.0};
  double q_[4] = {1.0, 0.0, 0.0, 0.0};
  ceres::Problem problem_;
  ceres::Solver::Options options_;
  ceres::Solver::Summary summary_;
};

}  // namespace

std::unique_ptr<FkSolver> makeCeres(const Geometry& geometry, bool autodiff) {
  return std::make_unique<CeresFk>(geometry, autodiff);
}

}  // namespace hexapose::fk_peers::detail
