#include "hexapose/kinematics/assembly_modes.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {

bool AssemblyModeOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (starts < 1) return fail("starts must be >= 1");
  if (!(distinct_position > 0.0) || !(distinct_rotation > 0.0)) return fail("distinct tolerances must be > 0");
  std::string newton_why;
  if (!newton.isValid(&newton_why)) return fail("newton: " + newton_why);
  return true;
}

namespace {

Mat3 uniformRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q;
  double n2 = 0.0;
  do {
    q = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng));
    n2 = q.squaredNorm();
  } while (n2 < 1e-12);
  return q.normalized().toRotationMatrix();
}

// Positions that best fit the lengths for attitude R (see the header): one least-squares
// position, or two when the linear equations lose a direction.
int seedPositions(const Geometry& g, const StrutLengths& l, const Mat3& R, Vec3 out[2]) {
  Joints c;
  for (int k = 0; k < 6; ++k) c.col(k) = R * g.P_p.col(k) - g.B_b.col(k);
  Eigen::Matrix<double, 5, 3> A;
  Eigen::Matrix<double, 5, 1> b;
  for (int k = 1; k < 6; ++k) {
    A.row(k - 1) = 2.0 * (c.col(k) - c.col(0)).transpose();
    b[k - 1] = l[k] * l[k] - l[0] * l[0] - c.col(k).squaredNorm() + c.col(0).squaredNorm();
  }
  // Normal equations M p = A^T b through the eigen-decomposition of M = A^T A (3x3, cheap):
  // the eigenvalues show whether a direction is lost (sigma ratio < 1e-6).
  const Mat3 M = A.transpose() * A;
  const Vec3 Atb = A.transpose() * b;
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(M);
  const Vec3& lambda = eig.eigenvalues();  // ascending
  const Mat3& V = eig.eigenvectors();
  if (!(lambda(2) > 0.0)) return 0;
  const bool rank3 = lambda(0) > 1e-12 * lambda(2);
  Vec3 p0 = Vec3::Zero();
  for (int i = rank3 ? 0 : 1; i < 3; ++i) p0 += V.col(i) * (V.col(i).dot(Atb) / lambda(i));
  if (rank3) {
    out[0] = p0;
    return 1;
  }
  // Rank 2: minimum-norm solution p0 plus t v along the lost direction v, t from strut 1.
  const Vec3 v = V.col(0);
  const Vec3 w = p0 + c.col(0);
  // |w + t v|^2 = l1^2  ->  t^2 + 2 (w.v) t + |w|^2 - l1^2 = 0
  const double half_b = w.dot(v);
  const double disc = half_b * half_b - (w.squaredNorm() - l[0] * l[0]);
  if (disc < 0.0) {
    out[0] = p0 - half_b * v;
    return 1;
  }
  const double root = std::sqrt(disc);
  out[0] = p0 + (-half_b + root) * v;
  out[1] = p0 + (-half_b - root) * v;
  return 2;
}

}  // namespace

AssemblyModes allAssemblyModes(const Geometry& g, const StrutLengths& lengths, const AssemblyModeOptions& options) {
  AssemblyModes result;
  std::mt19937_64 rng(options.seed);
  auto known = [&](const Pose& T) {
    for (const auto& m : result.modes) {
      if ((m.T_b_p.p - T.p).norm() < options.distinct_position &&
          logSO3(m.T_b_p.R.transpose() * T.R).norm() < options.distinct_rotation) {
        return true;
      }
    }
    return false;
  };
  for (int start = 0; start < options.starts; ++start) {
    const Mat3 R = uniformRotation(rng);
    Vec3 positions[2];
    const int n = seedPositions(g, lengths, R, positions);
    for (int i = 0; i < n; ++i) {
      Pose T;
      const FkSummary s = forwardKinematics(g, lengths, Pose{R, positions[i]}, &T, options.newton);
      ++result.starts;
      const bool fits = (s.status == FkStatus::Converged || s.status == FkStatus::Singular) &&
                        s.residual <= options.newton.residual_tolerance;
      if (!fits) continue;
      ++result.converged_starts;
      if (known(T)) continue;
      AssemblyMode mode;
      mode.T_b_p = T;
      mode.status = s.status;
      mode.residual = s.residual;
      mode.rcond = s.rcond;
      mode.singular_value_ratio = singularValueRatio(g, T);
      result.modes.push_back(mode);
      result.last_new_start = result.starts - 1;
    }
  }
  const double scale = std::max(g.P_p.colwise().norm().maxCoeff(), 1e-3);
  auto distance = [&](const AssemblyMode& m) {
    const Vec6 xi = poseError(g.T_b_p_home, m.T_b_p);
    return xi.head<3>().norm() + scale * xi.tail<3>().norm();
  };
  std::sort(result.modes.begin(), result.modes.end(),
            [&](const AssemblyMode& a, const AssemblyMode& b) { return distance(a) < distance(b); });
  return result;
}

}  // namespace hexapose
