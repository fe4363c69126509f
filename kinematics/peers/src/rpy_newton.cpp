// The Newton iteration most open-source CNC hexapod kinematics modules run, written here from
// that description: unknowns (x, y, z, roll, pitch, yaw), R = Rz(yaw) Ry(pitch) Rx(roll), the
// Jacobian rows [n_k^T, ((R P_k) x n_k)^T] of the base-frame (angular-velocity) perturbation,
// and the angular part of the step added straight to (roll, pitch, yaw). That treats the
// angular velocity as the rate of the Euler angles, which holds only at zero attitude, so
// the iteration converges linearly (or not at all) away from it. Stop: max |l(T) - l| <= 1e-10 m;
// the same pivot-ratio singularity screen as hexapose.
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "factories.hpp"

namespace hexapose::fk_peers::detail {
namespace {

class RpyNewton final : public FkSolver {
 public:
  explicit RpyNewton(const Geometry& g) : g_(g) {}
  const char* name() const override { return "rpy-newton"; }

  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult out;
    Vec3 p = seed.p;
    Vec3 rpy = rpyFromRotation(seed.R);
    if (rejectNonFiniteInput(lengths, seed, &out)) return out;
    Mat66 J;
    Vec6 r;
    for (int iteration = 0;; ++iteration) {
      const Mat3 R = rotationFromRpyFast(rpy);
      double residual = 0.0;
      for (int k = 0; k < 6; ++k) {
        const Vec3 c = R * g_.P_p.col(k);
        const Vec3 s = c + p - g_.B_b.col(k);
        const double l = s.norm();
        r[k] = lengths[k] - l;
        residual = std::max(residual, std::abs(r[k]));
        const Vec3 n = s / l;
        J.block<1, 3>(k, 0) = n.transpose();
        J.block<1, 3>(k, 3) = c.cross(n).transpose();
      }
      out.T_b_p = Pose{R, p};
      out.iterations = iteration;
      if (!std::isfinite(residual)) {
        out.status = SolveStatus::NonFinite;
        out.detail = "non_finite";
        return out;
      }
      if (residual <= kTolerance) {
        out.status = SolveStatus::Converged;
        out.detail = "converged";
        return out;
      }
      if (iteration >= kMaxIterations) {
        out.status = SolveStatus::MaxIterations;
        out.detail = "max_iterations";
        return out;
      }
      lu_.compute(J);
      const auto d = lu_.matrixLU().diagonal().cwiseAbs();
      if (!(d.minCoeff() > 1e-10 * d.maxCoeff())) {
        out.status = SolveStatus::Singular;
        out.detail = "singular";
        return out;
      }
      const Vec6 step = lu_.solve(r);
      p += step.head<3>();
      rpy += step.tail<3>();  // the baseline's shortcut: angular velocity taken as Euler-angle rate
    }
  }

 private:
  // [m]: the loosest power of ten that reaches 1e-9 m / 1e-9 rad on every tracking, cold and
  // imu case (measured with fk-bench; 1e-9 does not). hexapose itself stops at 1e-12.
  static constexpr double kTolerance = 1e-10;
  static constexpr int kMaxIterations = 100;

  static Mat3 rotationFromRpyFast(const Vec3& rpy) {
    const double cr = std::cos(rpy.x()), sr = std::sin(rpy.x());
    const double cp = std::cos(rpy.y()), sp = std::sin(rpy.y());
    const double cy = std::cos(rpy.z()), sy = std::sin(rpy.z());
    Mat3 R;
    R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
        sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
        -sp, cp * sr, cp * cr;
    return R;
  }

  Geometry g_;
  Eigen::PartialPivLU<Mat66> lu_;
};

}  // namespace

std::unique_ptr<FkSolver> makeRpyNewton(const Geometry& geometry) { return std::make_unique<RpyNewton>(geometry); }

}  // namespace hexapose::fk_peers::detail
