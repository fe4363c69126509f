// Property tests of the Lie-group core (hexapose/lie), typed over double and float, plus
// ceres::Jet (the scalar of the Ceres autodiff peers): Exp o Log and Log o Exp, every Jacobian
// against central differences, the small-angle branches (0, 1e-9, 1e-4, the branch thresholds)
// and the angles near pi, for SO(3) and SE(3).
#include <ceres/jet.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "hexapose/lie/se3.hpp"

namespace hexapose::lie {
namespace {

// Per-scalar tolerances: central differences with step h have error ~h^2 (truncation) plus
// ~eps/h (rounding); exact identities hold to a few eps.
template <typename S>
struct Tol;
template <>
struct Tol<double> {
  static constexpr double h = 1e-6;
  static constexpr double jacobian = 2e-8;
  static constexpr double identity = 1e-13;
  static constexpr double pi_margin = 1e-6;  // nearest approach to pi tested
};
template <>
struct Tol<float> {
  static constexpr double h = 3e-3;
  static constexpr double jacobian = 2e-3;
  static constexpr double identity = 2e-6;
  static constexpr double pi_margin = 1e-3;
};

template <typename S>
std::vector<double> testAngles() {
  const double pi = std::numbers::pi;
  const double small = std::sqrt(smallAngleSquared<S>());  // the series / closed-form threshold
  return {0.0, 1e-9, 1e-4, 1e-2, 0.999 * small, 1.001 * small, 0.5, 1.0, 2.0, 3.0, pi - 1e-2, pi - Tol<S>::pi_margin};
}

template <typename S>
std::vector<Vector3<S>> testAxes() {
  std::vector<Vector3<S>> axes = {Vector3<S>(1, 0, 0), Vector3<S>(0, 0, 1), Vector3<S>(0.3, -0.5, 0.8),
                                  Vector3<S>(-0.7, 0.2, 0.1)};
  for (auto& a : axes) a.normalize();
  return axes;
}

template <typename S>
Matrix3<S> numericRightJacobianOfExp(const Vector3<S>& phi) {
  const S h = S(Tol<S>::h);
  const Matrix3<S> Rt = expSO3<S>(phi).transpose();
  Matrix3<S> J;
  for (int i = 0; i < 3; ++i) {
    Vector3<S> e = Vector3<S>::Zero();
    e[i] = h;
    J.col(i) =
        (logSO3<S>(Rt * expSO3<S>(Vector3<S>(phi + e))) - logSO3<S>(Rt * expSO3<S>(Vector3<S>(phi - e)))) / (S(2) * h);
  }
  return J;
}

template <typename S>
Matrix3<S> numericLeftJacobianOfExp(const Vector3<S>& phi) {
  const S h = S(Tol<S>::h);
  const Matrix3<S> Rt = expSO3<S>(phi).transpose();
  Matrix3<S> J;
  for (int i = 0; i < 3; ++i) {
    Vector3<S> e = Vector3<S>::Zero();
    e[i] = h;
    J.col(i) =
        (logSO3<S>(expSO3<S>(Vector3<S>(phi + e)) * Rt) - logSO3<S>(expSO3<S>(Vector3<S>(phi - e)) * Rt)) / (S(2) * h);
  }
  return J;
}

// d Log(R Exp(d)) / d d at d = 0.
template <typename S>
Matrix3<S> numericJacobianOfLog(const Matrix3<S>& R) {
  const S h = S(Tol<S>::h);
  Matrix3<S> J;
  for (int i = 0; i < 3; ++i) {
    Vector3<S> e = Vector3<S>::Zero();
    e[i] = h;
    J.col(i) =
        (logSO3<S>(Matrix3<S>(R * expSO3<S>(e))) - logSO3<S>(Matrix3<S>(R * expSO3<S>(Vector3<S>(-e))))) / (S(2) * h);
  }
  return J;
}

template <typename S>
double maxAbs(const Eigen::MatrixBase<S>& m) {
  return static_cast<double>(m.cwiseAbs().maxCoeff());
}

template <typename S>
class LieTest : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(LieTest, Scalars);

TYPED_TEST(LieTest, HatVeeAndCross) {
  using S = TypeParam;
  const Vector3<S> a(0.3, -1.2, 2.0), b(-0.4, 0.5, 0.7);
  EXPECT_LE(maxAbs(Vector3<S>(hat<S>(a) * b - a.cross(b))), Tol<S>::identity * 4);
  EXPECT_LE(maxAbs(Vector3<S>(vee<S>(hat<S>(a)) - a)), 0.0);
  EXPECT_LE(maxAbs(Matrix3<S>(hat<S>(a) + hat<S>(a).transpose())), 0.0);
}

TYPED_TEST(LieTest, ExpIsARotationAndLogInvertsIt) {
  using S = TypeParam;
  for (const double angle : testAngles<S>()) {
    for (const auto& axis : testAxes<S>()) {
      const Vector3<S> phi = S(angle) * axis;
      const Matrix3<S> R = expSO3<S>(phi);
      EXPECT_LE(maxAbs(Matrix3<S>(R.transpose() * R - Matrix3<S>::Identity())), Tol<S>::identity) << angle;
      EXPECT_NEAR(static_cast<double>(R.determinant()), 1.0, Tol<S>::identity) << angle;
      // Log o Exp: relative to the angle (1e-9 rad comes back to its own precision).
      EXPECT_LE(maxAbs(Vector3<S>(logSO3<S>(R) - phi)), Tol<S>::identity * std::max(1.0, angle) * 8)
          << "angle " << angle << " axis " << axis.transpose();
      if (angle > 0.0) {
        EXPECT_LE(maxAbs(Vector3<S>(logSO3<S>(R) - phi)) / angle, 8 * Tol<S>::identity) << "angle " << angle;
      }
    }
  }
}

TYPED_TEST(LieTest, ExpOfLogIsTheRotationUpToPi) {
  using S = TypeParam;
  // Rotations by exactly pi (Log's hardest case: the quaternion's w is 0) and generic ones.
  std::vector<Matrix3<S>> rotations = {Matrix3<S>::Identity(), Vector3<S>(1, -1, -1).asDiagonal(),
                                       Vector3<S>(-1, 1, -1).asDiagonal(), Vector3<S>(-1, -1, 1).asDiagonal()};
  for (const double angle : testAngles<S>()) {
    for (const auto& axis : testAxes<S>()) rotations.push_back(expSO3<S>(Vector3<S>(S(angle) * axis)));
  }
  for (const auto& R : rotations) {
    const Vector3<S> phi = logSO3<S>(R);
    EXPECT_LE(static_cast<double>(phi.norm()), std::numbers::pi * (1 + Tol<S>::identity));
    EXPECT_LE(maxAbs(Matrix3<S>(expSO3<S>(phi) - R)), 4 * Tol<S>::identity) << R;
  }
}

TYPED_TEST(LieTest, SO3JacobiansMatchCentralDifferences) {
  using S = TypeParam;
  for (const double angle : testAngles<S>()) {
    if (angle > std::numbers::pi - 2 * Tol<S>::h - 1e-3) continue;  // a step across pi wraps Log
    for (const auto& axis : testAxes<S>()) {
      const Vector3<S> phi = S(angle) * axis;
      Matrix3<S> J_R_phi;
      const Matrix3<S> R = expSO3<S>(phi, &J_R_phi);
      const Matrix3<S> Jr = rightJacobianSO3<S>(phi), Jl = leftJacobianSO3<S>(phi);
      EXPECT_LE(maxAbs(Matrix3<S>(J_R_phi - Jr)), 0.0);
      EXPECT_LE(maxAbs(Matrix3<S>(Jr - numericRightJacobianOfExp<S>(phi))), Tol<S>::jacobian) << "angle " << angle;
      EXPECT_LE(maxAbs(Matrix3<S>(Jl - numericLeftJacobianOfExp<S>(phi))), Tol<S>::jacobian) << "angle " << angle;
      EXPECT_LE(maxAbs(Matrix3<S>(Jl - Jr.transpose())), Tol<S>::identity);
      Matrix3<S> J_phi_R;
      logSO3<S>(R, &J_phi_R);
      EXPECT_LE(maxAbs(Matrix3<S>(J_phi_R - numericJacobianOfLog<S>(R))), Tol<S>::jacobian) << "angle " << angle;
    }
  }
}

TYPED_TEST(LieTest, SO3JacobianInverses) {
  using S = TypeParam;
  for (const double angle : testAngles<S>()) {
    for (const auto& axis : testAxes<S>()) {
      const Vector3<S> phi = S(angle) * axis;
      const Matrix3<S> I = Matrix3<S>::Identity();
      // Jr^-1 grows like 1 / (pi - t) towards 2 pi; up to pi it stays below ~2.5.
      EXPECT_LE(maxAbs(Matrix3<S>(rightJacobianInverseSO3<S>(phi) * rightJacobianSO3<S>(phi) - I)),
                8 * Tol<S>::identity)
          << angle;
      EXPECT_LE(maxAbs(Matrix3<S>(leftJacobianInverseSO3<S>(phi) * leftJacobianSO3<S>(phi) - I)), 8 * Tol<S>::identity)
          << angle;
    }
  }
}

// The series and the closed forms agree where one hands over to the other, coefficient by
// coefficient (a wrong series term or a wrong closed form shows up as a jump).
TYPED_TEST(LieTest, SmallAngleBranchesAreContinuous) {
  using S = TypeParam;
  // Just below the threshold the series, at it the closed forms.
  const double t2 = smallAngleSquared<S>();
  const SO3Coefficients<S> below = so3Coefficients<S>(S(std::nextafter(t2, 0.0)));
  const SO3Coefficients<S> above = so3Coefficients<S>(S(t2));
  const double k[6][2] = {{below.a, above.a}, {below.b, above.b}, {below.c, above.c},
                          {below.d, above.d}, {below.e, above.e}, {below.f, above.f}};
  // The closed forms of c, d, e and f cancel to t^2 or t^4 of their leading term: the
  // rounding left over is ~eps / t^2 and ~eps / t^4 (relative).
  const double eps = std::numeric_limits<S>::epsilon();
  const double rel[6] = {4 * eps, 4 * eps, 8 * eps / t2, 8 * eps / t2, 8 * eps / t2, 400 * eps / (t2 * t2)};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(k[i][0] / k[i][1], 1.0, rel[i]) << "coefficient " << i;
  // and at 0 they are the series' constant terms
  const SO3Coefficients<S> zero = so3Coefficients<S>(S(0));
  EXPECT_EQ(zero.a, S(1));
  EXPECT_EQ(zero.b, S(0.5));
  EXPECT_NEAR(static_cast<double>(zero.c), 1.0 / 6, 1e-7);
  EXPECT_NEAR(static_cast<double>(zero.d), 1.0 / 12, 1e-7);
  EXPECT_NEAR(static_cast<double>(zero.e), 1.0 / 24, 1e-7);
  EXPECT_NEAR(static_cast<double>(zero.f), 1.0 / 120, 1e-7);
}

template <typename S>
std::vector<Vector6<S>> testTwists() {
  std::vector<Vector6<S>> xis;
  for (const double angle : testAngles<S>()) {
    for (const auto& axis : testAxes<S>()) {
      Vector6<S> xi;
      xi << S(0.12), S(-0.3), S(0.25), S(angle) * axis;
      xis.push_back(xi);
    }
  }
  return xis;
}

TYPED_TEST(LieTest, SE3ExpLogRoundTrips) {
  using S = TypeParam;
  for (const auto& xi : testTwists<S>()) {
    const SE3<S> T = expSE3<S>(xi);
    EXPECT_LE(maxAbs(Vector6<S>(logSE3<S>(T) - xi)), 16 * Tol<S>::identity) << xi.transpose();
    const SE3<S> back = expSE3<S>(logSE3<S>(T));
    EXPECT_LE(maxAbs(Matrix3<S>(back.R - T.R)), 8 * Tol<S>::identity);
    EXPECT_LE(maxAbs(Vector3<S>(back.p - T.p)), 8 * Tol<S>::identity);
    // the translation of Exp is Jl(phi) rho; at phi = 0 it is rho itself
    EXPECT_LE(maxAbs(Vector3<S>(T.p - leftJacobianSO3<S>(Vector3<S>(xi.template tail<3>())) * xi.template head<3>())),
              4 * Tol<S>::identity);
  }
}

TYPED_TEST(LieTest, SE3JacobiansMatchCentralDifferences) {
  using S = TypeParam;
  const S h = S(Tol<S>::h);
  for (const auto& xi : testTwists<S>()) {
    if (static_cast<double>(xi.template tail<3>().norm()) > std::numbers::pi - 1e-3 - 2 * Tol<S>::h) continue;
    Matrix6<S> J_T_xi;
    const SE3<S> T = expSE3<S>(xi, &J_T_xi);
    const SE3<S> Ti = T.inverse();
    Matrix6<S> Jr_fd, Jl_fd, Jlog_fd;
    for (int i = 0; i < 6; ++i) {
      Vector6<S> e = Vector6<S>::Zero();
      e[i] = h;
      const SE3<S> Tp = expSE3<S>(Vector6<S>(xi + e)), Tm = expSE3<S>(Vector6<S>(xi - e));
      Jr_fd.col(i) = (logSE3<S>(Ti * Tp) - logSE3<S>(Ti * Tm)) / (S(2) * h);
      Jl_fd.col(i) = (logSE3<S>(Tp * Ti) - logSE3<S>(Tm * Ti)) / (S(2) * h);
      Jlog_fd.col(i) = (logSE3<S>(T * expSE3<S>(e)) - logSE3<S>(T * expSE3<S>(Vector6<S>(-e)))) / (S(2) * h);
    }
    const double tol = 4 * Tol<S>::jacobian;
    EXPECT_LE(maxAbs(Matrix6<S>(J_T_xi - rightJacobianSE3<S>(xi))), 0.0);
    EXPECT_LE(maxAbs(Matrix6<S>(J_T_xi - Jr_fd)), tol) << xi.transpose();
    EXPECT_LE(maxAbs(Matrix6<S>(leftJacobianSE3<S>(xi) - Jl_fd)), tol) << xi.transpose();
    Matrix6<S> J_xi_T;
    logSE3<S>(T, &J_xi_T);
    EXPECT_LE(maxAbs(Matrix6<S>(J_xi_T - Jlog_fd)), tol) << xi.transpose();
    const Matrix6<S> I = Matrix6<S>::Identity();
    EXPECT_LE(maxAbs(Matrix6<S>(leftJacobianInverseSE3<S>(xi) * leftJacobianSE3<S>(xi) - I)), 16 * Tol<S>::identity);
    EXPECT_LE(maxAbs(Matrix6<S>(rightJacobianInverseSE3<S>(xi) * rightJacobianSE3<S>(xi) - I)), 16 * Tol<S>::identity);
  }
}

TYPED_TEST(LieTest, SE3AdjointMovesAPerturbationAcross) {
  using S = TypeParam;
  Vector6<S> xi_T;
  xi_T << S(0.4), S(-0.1), S(0.9), S(0.3), S(-1.1), S(0.6);
  const SE3<S> T = expSE3<S>(xi_T);
  for (const auto& xi : testTwists<S>()) {
    const SE3<S> lhs = T * expSE3<S>(xi) * T.inverse();
    const SE3<S> rhs = expSE3<S>(Vector6<S>(adjointSE3<S>(T) * xi));
    EXPECT_LE(maxAbs(Matrix3<S>(lhs.R - rhs.R)), 16 * Tol<S>::identity) << xi.transpose();
    EXPECT_LE(maxAbs(Vector3<S>(lhs.p - rhs.p)), 32 * Tol<S>::identity) << xi.transpose();
  }
}

// The same templates with ceres::Jet: autodiff through expSO3 and logSO3 gives the Jacobians
// the core states (Jr, Jr^-1), including at phi = 0 where a sqrt would have no derivative.
using Jet3 = ceres::Jet<double, 3>;

TEST(LieJet, AutodiffOfExpAndLogGivesTheCoreJacobians) {
  for (const double angle : testAngles<double>()) {
    for (const auto& axis : testAxes<double>()) {
      const Vector3<double> phi0 = angle * axis;
      // d/dphi of Exp(phi0)^T Exp(phi0 + dphi) is hat(Jr(phi0) e_i) per column i.
      Vector3<Jet3> phi;
      for (int i = 0; i < 3; ++i) phi[i] = Jet3(phi0[i], i);
      const Matrix3<Jet3> R = expSO3<Jet3>(phi);
      const Matrix3<double> R0 = expSO3<double>(phi0);
      const Matrix3<double> Jr = rightJacobianSO3<double>(phi0);
      for (int i = 0; i < 3; ++i) {
        Matrix3<double> dR;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) dR(r, c) = R(r, c).v[i];
        }
        EXPECT_LE(maxAbs(Vector3<double>(vee<double>(R0.transpose() * dR) - Jr.col(i))), 1e-12) << "angle " << angle;
        EXPECT_LE(maxAbs(Matrix3<double>(dR - R0 * hat<double>(Vector3<double>(Jr.col(i))))), 1e-12);
      }
      if (angle > std::numbers::pi - 1e-3) continue;
      // d/dd of Log(R0 Exp(dd)) at dd = 0 is Jr^-1(phi0).
      Vector3<Jet3> d;
      for (int i = 0; i < 3; ++i) d[i] = Jet3(0.0, i);
      const Vector3<Jet3> phi1 = logSO3<Jet3>(Matrix3<Jet3>(R0.cast<Jet3>() * expSO3<Jet3>(d)));
      const Matrix3<double> Jri = rightJacobianInverseSO3<double>(phi0);
      for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(phi1[r].a, phi0[r], 1e-12);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(phi1[r].v[i], Jri(r, i), 1e-9) << "angle " << angle;
      }
    }
  }
}

}  // namespace
}  // namespace hexapose::lie
