// imu::fitBiasModel (paper eq. 2) by Ceres Levenberg-Marquardt: the target hexapose::imu_fit, so
// that hexapose::imu (and fusion above it) need no Ceres. The model, its options and summary
// types are in hexapose::imu (bias_model.cpp).
#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "hexapose/imu/bias_model.hpp"

namespace hexapose::imu {

namespace {

// One residual per sample: e_k = y_k - (C0 + C1 exp(-tau_k / T)), tau_k = t_k - t_0.
// Parameters are (C0, C1, T) in one block so the covariance is a single 3x3 block.
struct DriftResidual {
  DriftResidual(double tau, double y) : tau_(tau), y_(y) {}
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = T(y_) - (p[0] + p[1] * exp(-T(tau_) / p[2]));
    return true;
  }
  double tau_, y_;
};

// Variable projection for the starting values: for fixed T the model is linear in (C0, C1).
double linearFit(std::span<const double> tau, std::span<const double> y, double T, double* c0, double* c1) {
  double s11 = 0, s1e = 0, see = 0, sy = 0, sye = 0;
  const double n = static_cast<double>(tau.size());
  for (std::size_t k = 0; k < tau.size(); ++k) {
    const double e = std::exp(-tau[k] / T);
    s1e += e;
    see += e * e;
    sy += y[k];
    sye += y[k] * e;
  }
  s11 = n;
  const double det = s11 * see - s1e * s1e;
  if (!(std::abs(det) > 1e-300)) return std::numeric_limits<double>::infinity();
  *c0 = (see * sy - s1e * sye) / det;
  *c1 = (s11 * sye - s1e * sy) / det;
  double cost = 0.0;
  for (std::size_t k = 0; k < tau.size(); ++k) {
    const double r = y[k] - (*c0 + *c1 * std::exp(-tau[k] / T));
    cost += r * r;
  }
  return cost;
}

}  // namespace

BiasFitSummary fitBiasModel(std::span<const double> t, std::span<const double> y, const BiasFitOptions& options) {
  BiasFitSummary summary;
  if (!options.isValid(&summary.message)) {
    summary.status = BiasFitStatus::InvalidOptions;
    return summary;
  }
  if (t.size() != y.size() || t.size() < 8) {
    summary.status = BiasFitStatus::TooShort;
    summary.message = "need at least 8 samples with equal t and y lengths";
    return summary;
  }
  const std::size_t n = t.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) {
      summary.status = BiasFitStatus::NonFinite;
      summary.bad_index = k;
      summary.message = "non-finite sample";
      return summary;
    }
    if (k > 0 && !(t[k] > t[k - 1])) {
      summary.status = BiasFitStatus::NonMonotonicTime;
      summary.bad_index = k;
      summary.message = "time not strictly increasing";
      return summary;
    }
  }
  std::vector<double> tau(n);
  for (std::size_t k = 0; k < n; ++k) tau[k] = t[k] - t[0];
  const double duration = tau.back();

  // Starting values by a log-spaced scan over T.
  double best_cost = std::numeric_limits<double>::infinity();
  BiasModel start{y[0], 0.0, duration, t[0]};
  const double lo = std::log(options.min_time_constant_factor * duration);
  const double hi = std::log(options.max_time_constant_factor * duration);
  for (int i = 0; i < options.start_grid; ++i) {
    const double T = std::exp(lo + (hi - lo) * i / (options.start_grid - 1));
    double c0 = 0, c1 = 0;
    const double cost = linearFit(tau, y, T, &c0, &c1);
    if (cost < best_cost) {
      best_cost = cost;
      start = {c0, c1, T, t[0]};
    }
  }
  summary.initial_model = start;

  double p[3] = {start.c0, start.c1, start.time_constant};
  ceres::Problem problem;
  for (std::size_t k = 0; k < n; ++k) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DriftResidual, 1, 3>(new DriftResidual(tau[k], y[k])),
                             nullptr, p);
  }
  problem.SetParameterLowerBound(p, 2, 1e-6 * duration);
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.parameter_tolerance = options.parameter_tolerance;
  so.gradient_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  summary.iterations = static_cast<int>(cs.iterations.size());
  summary.final_cost = cs.final_cost;
  summary.message = cs.BriefReport();
  summary.model = {p[0], p[1], p[2], t[0]};

  std::vector<double> e(n);
  for (std::size_t k = 0; k < n; ++k) e[k] = y[k] - summary.model.evaluate(t[k]);
  summary.residuals = residualStatistics(e);
  const double rho = std::clamp(summary.residuals.autocorr_lag1, 0.0, 0.999);
  summary.correlation_inflation = std::sqrt((1.0 + rho) / (1.0 - rho));

  const bool converged =
      cs.termination_type == ceres::CONVERGENCE && std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  if (!converged) {
    summary.status = BiasFitStatus::NoConvergence;
    return summary;
  }
  // Covariance of the unweighted problem: (J^T J)^-1 s^2, s^2 = 2 cost / (n - 3). Built from
  // the analytic Jacobian (C0, C1, T columns) so a rank-deficient case is detected by its
  // eigenvalues rather than by a failing factorisation.
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double ex = std::exp(-tau[k] / p[2]);
    const Eigen::Vector3d j(1.0, ex, p[1] * ex * tau[k] / (p[2] * p[2]));
    JtJ += j * j.transpose();
  }
  // Scale to unit diagonal before judging the rank (the columns differ by orders of magnitude).
  const Eigen::Vector3d d = JtJ.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::Matrix3d S = d.asDiagonal() * JtJ * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
  const double s2 = 2.0 * cs.final_cost / static_cast<double>(n - 3);
  if (!(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(2))) {
    summary.status = BiasFitStatus::Degenerate;
    summary.covariance.setConstant(std::numeric_limits<double>::infinity());
    summary.sigma_c0 = summary.sigma_c1 = summary.sigma_time_constant = std::numeric_limits<double>::infinity();
    return summary;
  }
  const Eigen::Matrix3d Sinv =
      eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  summary.covariance = s2 * (d.asDiagonal() * Sinv * d.asDiagonal());
  summary.sigma_c0 = std::sqrt(summary.covariance(0, 0));
  summary.sigma_c1 = std::sqrt(summary.covariance(1, 1));
  summary.sigma_time_constant = std::sqrt(summary.covariance(2, 2));
  summary.status = BiasFitStatus::Converged;
  return summary;
}

}  // namespace hexapose::imu
