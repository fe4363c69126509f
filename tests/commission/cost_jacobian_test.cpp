// The hand-chained Jacobians of EncoderCost and ImuCost (commission/src/residuals.hpp) against
// Ceres autodiff of the same residual functors, at random samples and parameters.
#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <random>
#include <vector>

#include "../../commission/src/residuals.hpp"

namespace hexapose::commission::detail {
namespace {

std::mt19937 rng(7);
double uni(double scale) { return std::uniform_real_distribution<double>(-scale, scale)(rng); }
template <int N>
Eigen::Matrix<double, N, 1> rand(double scale) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = uni(scale);
  return v;
}

Sample randomSample(double t) {
  Sample s;
  s.t = t;
  s.observed = rand<6>(1e-5);
  s.J = Mat66::Identity() + Mat66::Random() * 0.3;
  s.A = Mat66::Random();
  s.f_c = rand<3>(5.0) + Vec3(0, 0, 9.8);
  s.w_c = rand<3>(0.5);
  s.dw_c = rand<3>(5.0);
  s.f_cf = rand<3>(5.0) + Vec3(0, 0, 9.8);
  s.w_cf = rand<3>(0.5);
  s.dw_cf = rand<3>(5.0);
  s.load_rate = rand<6>(50.0);
  s.side = rand<6>(1.0);
  for (int k = 0; k < 6; ++k) s.untouched[k] = k == 2 ? 1.0 : 0.0;
  return s;
}

/// Compares the analytic cost with autodiff over every block; returns the worst relative gap.
double worstGap(const ceres::CostFunction& analytic, const ceres::CostFunction& autodiff,
                std::vector<std::vector<double>>& params) {
  const std::vector<int32_t>& sizes = analytic.parameter_block_sizes();
  std::vector<const double*> p;
  for (auto& v : params) p.push_back(v.data());
  std::vector<std::vector<double>> ja(sizes.size()), jd(sizes.size());
  std::vector<double*> pa, pd;
  for (size_t b = 0; b < sizes.size(); ++b) {
    ja[b].assign(6 * static_cast<size_t>(sizes[b]), 0.0);
    jd[b].assign(6 * static_cast<size_t>(sizes[b]), 0.0);
    pa.push_back(ja[b].data());
    pd.push_back(jd[b].data());
  }
  double ra[6], rd[6];
  EXPECT_TRUE(analytic.Evaluate(p.data(), ra, pa.data()));
  EXPECT_TRUE(autodiff.Evaluate(p.data(), rd, pd.data()));
  double worst = 0.0;
  for (int k = 0; k < 6; ++k) worst = std::max(worst, std::abs(ra[k] - rd[k]) / (1.0 + std::abs(rd[k])));
  for (size_t b = 0; b < sizes.size(); ++b)
    for (size_t e = 0; e < ja[b].size(); ++e)
      worst = std::max(worst, std::abs(ja[b][e] - jd[b][e]) / (1.0 + std::abs(jd[b][e])));
  return worst;
}

TEST(CommissionCosts, EncoderJacobianMatchesAutodiff) {
  for (int trial = 0; trial < 20; ++trial) {
    const Sample s = randomSample(0.0);
    // Odd trials with the deviation's phi'' in the load (IdentifyOptions::load_angular_acceleration).
    const EncoderResidual r{&s, 0.002, std::uniform_real_distribution<double>(0, 1)(rng), 1e6, trial % 2 == 1};
    EncoderCost analytic(r);
    ceres::AutoDiffCostFunction<EncoderResidual, 6, 6, 6, 6, 6, 6, 3, 3, 6, 6, 6> autodiff(
        new EncoderResidual(r));  // owned: deleted with it
    std::vector<std::vector<double>> params;
    for (int q = 0; q < 4; ++q) {
      const Vec6 c = rand<6>(1e-4);
      params.emplace_back(c.data(), c.data() + 6);
    }
    for (auto [n, scale, off] : {std::tuple{6, 1e-6, 4e-6},
                                 {3, 0.01, 0.03},
                                 {3, 0.03, 0.0},
                                 {6, 1e-4, 2e-4},
                                 {6, 2e-6, 5e-6},
                                 {6, 2e-6, 0.0}}) {
      std::vector<double> v(static_cast<size_t>(n));
      for (double& x : v) x = off + uni(scale);
      params.push_back(v);
    }
    EXPECT_LT(worstGap(analytic, autodiff, params), 1e-9) << "trial " << trial;
  }
}

// The IMU costs' parameter blocks at random: `control_points` spline control points, then
// b_a, S_a, b_g, S_g, the mount rotation, the lever arm and the time offset.
std::vector<std::vector<double>> imuParameters(int control_points) {
  std::vector<std::vector<double>> params;
  for (int q = 0; q < control_points; ++q) {
    const Vec6 c = rand<6>(1e-4);
    params.emplace_back(c.data(), c.data() + 6);
  }
  for (auto [n, scale] : {std::pair{3, 1e-2}, {9, 1e-3}, {3, 1e-3}, {9, 1e-3}, {3, 3e-3}, {3, 0.1}, {1, 3e-4}}) {
    std::vector<double> v(static_cast<size_t>(n));
    for (double& x : v) x = uni(scale);
    params.push_back(v);
  }
  return params;
}

TEST(CommissionCosts, ImuJacobianMatchesAutodiff) {
  std::vector<Sample> cmd;
  for (int i = 0; i < 50; ++i) cmd.push_back(randomSample(0.001 * i));
  for (int trial = 0; trial < 20; ++trial) {
    ImuResidual r;
    r.cmd = cmd.data();
    r.n = cmd.size();
    r.t_first = 0.0;
    r.dt = 0.001;
    r.t = 0.02 + 0.001 * (trial % 7) + 0.0003;
    r.filter_delay = 0.0011;
    r.h = 0.002;
    r.window_start = r.t - r.filter_delay - 0.0025 - (trial % 2) * 0.002;
    r.f_meas = rand<3>(5.0);
    r.w_meas = rand<3>(0.5);
    r.R_i_p = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    r.inv_sigma_f = Vec3(100, 120, 90);
    r.inv_sigma_w = Vec3(1e4, 2e4, 1e4);
    ImuCost analytic(r);
    ceres::AutoDiffCostFunction<ImuResidual, 6, 6, 6, 6, 6, 6, 3, 9, 3, 9, 3, 3, 1> autodiff(
        new ImuResidual(r));  // owned: deleted with it
    std::vector<std::vector<double>> params = imuParameters(5);
    EXPECT_LT(worstGap(analytic, autodiff, params), 1e-9) << "trial " << trial;
  }
}

TEST(CommissionCosts, FilteredImuJacobianMatchesAutodiff) {
  std::vector<Sample> cmd;
  for (int i = 0; i < 80; ++i) cmd.push_back(randomSample(0.001 * i));
  const std::vector<double> filter = {0.207, 0.489, 0.347, 0.0324, -0.056, -0.027, 0.001, 0.0065};
  for (int trial = 0; trial < 12; ++trial) {
    FilteredImuResidual r;
    r.cmd = cmd.data();
    r.n = cmd.size();
    r.t_first = 0.0;
    r.dt = 0.001;
    r.t = 0.04 + 0.001 * (trial % 7) + 0.0003;
    r.h = 0.002;
    r.K = 11;
    r.window_start = r.t - 0.0003 - 0.0095 - (trial % 2) * 0.002;
    r.filter = &filter;
    r.f_meas = rand<3>(5.0);
    r.w_meas = rand<3>(0.5);
    r.R_i_p = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    r.inv_sigma_f = Vec3(100, 120, 90);
    r.inv_sigma_w = Vec3(1e4, 2e4, 1e4);
    FilteredImuCost analytic(r);
    ceres::DynamicAutoDiffCostFunction<FilteredImuResidual, 16> autodiff(new FilteredImuResidual(r));
    for (int q = 0; q < r.K; ++q) autodiff.AddParameterBlock(6);
    for (int size : {3, 9, 3, 9, 3, 3, 1}) autodiff.AddParameterBlock(size);
    autodiff.SetNumResiduals(6);
    std::vector<std::vector<double>> params = imuParameters(r.K);
    EXPECT_LT(worstGap(analytic, autodiff, params), 1e-9) << "trial " << trial;
  }
}

}  // namespace
}  // namespace hexapose::commission::detail
