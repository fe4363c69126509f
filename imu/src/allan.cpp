#include "hexapose/imu/allan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hexapose::imu {

AllanAccumulator::AllanAccumulator() = default;

void AllanAccumulator::push(double x) {
  if (count_ == 0) {
    first_ = x;
    blocks_.push_back(std::make_unique<double[]>(kBlock));
    blocks_[0][0] = 0.0;  // theta_0
  }
  const size_t pos = count_ + 1;  // theta_pos = sum of the first pos samples
  if (pos / kBlock == blocks_.size()) blocks_.push_back(std::make_unique<double[]>(kBlock));
  running_ += x - first_;
  blocks_[pos / kBlock][pos % kBlock] = running_;
  ++count_;
}

std::vector<AllanPoint> AllanAccumulator::compute(double dt, int points_per_decade) const {
  std::vector<AllanPoint> points;
  const size_t n = count_;
  if (n < 9 || points_per_decade < 1) return points;
  const size_t m_max = n / 9;
  long last_m = 0;
  for (int i = 0;; ++i) {
    const long m = static_cast<long>(std::floor(std::pow(10.0, static_cast<double>(i) / points_per_decade)));
    if (m > static_cast<long>(m_max)) break;
    if (m == last_m) continue;
    last_m = m;
    // sigma^2 = 1 / (2 m^2 (n - 2m)) * sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2, in samples;
    // divided by nothing else because theta sums samples (not samples * dt).
    const size_t terms = n + 1 - 2 * static_cast<size_t>(m);
    // Runs of k where theta_k, theta_{k+m}, theta_{k+2m} each stay inside one block, so the
    // inner loop walks three plain pointers.
    double acc = 0.0;
    const size_t um = static_cast<size_t>(m);
    for (size_t k = 0; k < terms;) {
      const size_t i0 = k, i1 = k + um, i2 = k + 2 * um;
      const size_t len = std::min({terms - k, kBlock - i0 % kBlock, kBlock - i1 % kBlock, kBlock - i2 % kBlock});
      const double* p0 = &blocks_[i0 / kBlock][i0 % kBlock];
      const double* p1 = &blocks_[i1 / kBlock][i1 % kBlock];
      const double* p2 = &blocks_[i2 / kBlock][i2 % kBlock];
      double a0 = 0.0, a1 = 0.0;
      size_t j = 0;
      for (; j + 1 < len; j += 2) {
        const double d0 = p2[j] - 2.0 * p1[j] + p0[j];
        const double d1 = p2[j + 1] - 2.0 * p1[j + 1] + p0[j + 1];
        a0 += d0 * d0;
        a1 += d1 * d1;
      }
      if (j < len) {
        const double d = p2[j] - 2.0 * p1[j] + p0[j];
        a0 += d * d;
      }
      acc += a0 + a1;
      k += len;
    }
    const double md = static_cast<double>(m);
    const double var = acc / (2.0 * md * md * static_cast<double>(terms));
    AllanPoint p;
    p.tau = md * dt;
    p.deviation = std::sqrt(var);
    p.cluster_size = m;
    // Approximate relative error of the overlapping estimator (Lesage & Audoin style).
    p.relative_error = 1.0 / std::sqrt(2.0 * (static_cast<double>(n) / md - 1.0));
    points.push_back(p);
  }
  return points;
}

std::vector<AllanPoint> allanDeviation(std::span<const double> samples, double dt, int points_per_decade) {
  AllanAccumulator acc;
  for (double x : samples) acc.push(x);
  return acc.compute(dt, points_per_decade);
}

AllanFit fitAllan(std::span<const AllanPoint> points) {
  AllanFit fit;
  std::vector<const AllanPoint*> use;
  for (const auto& p : points) {
    if (!std::isfinite(p.deviation) || !std::isfinite(p.tau)) {
      fit.status = AllanFitStatus::NonFinite;
      return fit;
    }
    if (p.deviation > 0.0 && p.tau > 0.0) use.push_back(&p);
  }
  if (use.size() < 3) return fit;
  const double cB = 2.0 * std::numbers::ln2 / std::numbers::pi;
  const int rows = static_cast<int>(use.size());
  Eigen::MatrixXd A(rows, 3);
  Eigen::VectorXd y(rows);
  for (int r = 0; r < rows; ++r) {
    const AllanPoint& p = *use[r];
    const double s2 = p.deviation * p.deviation;
    // Relative residual of sigma^2, weighted by its uncertainty (2x that of sigma).
    const double w = 1.0 / (s2 * 2.0 * std::max(p.relative_error, 1e-6));
    A(r, 0) = w / p.tau;
    A(r, 1) = w * cB;
    A(r, 2) = w * p.tau / 3.0;
    y(r) = w * s2;
  }
  double best_cost = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (int mask = 1; mask < 8; ++mask) {
    std::vector<int> cols;
    for (int c = 0; c < 3; ++c)
      if (mask & (1 << c)) cols.push_back(c);
    Eigen::MatrixXd As(rows, static_cast<int>(cols.size()));
    for (size_t j = 0; j < cols.size(); ++j) As.col(static_cast<int>(j)) = A.col(cols[j]);
    const Eigen::VectorXd x = As.colPivHouseholderQr().solve(y);
    if ((x.array() < 0.0).any() || !x.allFinite()) continue;
    const double cost = (As * x - y).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best.setZero();
      for (size_t j = 0; j < cols.size(); ++j) best[cols[j]] = x[static_cast<int>(j)];
    }
  }
  if (!std::isfinite(best_cost)) {
    fit.status = AllanFitStatus::NonFinite;
    return fit;
  }
  fit.white_density = std::sqrt(best[0]);
  fit.bias_instability = std::sqrt(best[1]);
  fit.random_walk = std::sqrt(best[2]);
  double rr = 0.0;
  for (int r = 0; r < rows; ++r) {
    const AllanPoint& p = *use[r];
    const double model = best[0] / p.tau + cB * best[1] + best[2] * p.tau / 3.0;
    const double rel = model / (p.deviation * p.deviation) - 1.0;
    rr += rel * rel;
  }
  fit.rms_relative_residual = std::sqrt(rr / rows);
  fit.points_used = rows;
  fit.status = AllanFitStatus::Ok;
  return fit;
}

}  // namespace hexapose::imu
