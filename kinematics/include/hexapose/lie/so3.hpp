#pragma once
/// SO(3): the rotation group, header-only and templated on the scalar S (double, float, or a
/// ceres::Jet, so autodiff runs through the same formulas). Eigen only.
///
/// Tangent convention (one for hexapose: kinematics, imu, fusion and the FK peers):
///   - a tangent vector is a rotation vector phi in R^3 [rad]; R = Exp(phi) = exp(hat(phi));
///   - a perturbation is on the right, R (+) d = R Exp(d), unless a name says "left";
///   - an optional Jacobian output of out = f(in) is named J_out_in and is defined by
///       f(in (+) d) = f(in) (+) J_out_in d + O(|d|^2),
///     with (+) the right perturbation on a group and plain + on a vector. Hence
///       Exp(phi + d)    = Exp(phi) Exp(Jr(phi) d)           J_R_phi of expSO3 is Jr(phi)
///       Log(R Exp(d))   = Log(R) + Jr^-1(Log R) d           J_phi_R of logSO3 is Jr^-1(phi)
///     and the left Jacobian Jl(phi) = Jr(-phi) = Jr(phi)^T is the one of a left perturbation:
///       Exp(phi + d)    = Exp(Jl(phi) d) Exp(phi).
/// With t = |phi| and K = hat(phi) (Barfoot, "State Estimation for Robotics", sec. 7.1):
///   Exp(phi)   = I + sin t / t K + (1 - cos t) / t^2 K^2
///   Jl(phi)    = I + (1 - cos t) / t^2 K + (t - sin t) / t^3 K^2
///   Jl^-1(phi) = I - K / 2 + (1 - (t/2) cot(t/2)) / t^2 K^2,   Jr(phi) = Jl(-phi).
/// Every coefficient comes from its Taylor series (to t^6) below t^2 = smallAngleSquared<S>(),
/// where the closed forms cancel; the series need no sqrt, so Jets have exact derivatives at 0.
/// (float evaluates the coefficients in double.)
/// Log is exact up to t = pi (through the quaternion of R, Shepperd's branch choice).
#include <cmath>
#include <type_traits>

#include "hexapose/lie/types.hpp"

namespace hexapose::lie {

/// t^2 [rad^2] below which the coefficients come from their series (truncation < 1e-19).
/// float computes the coefficients in double (its own closed forms would lose most digits
/// near the threshold), so the value holds for every scalar.
template <typename S>
constexpr double smallAngleSquared() {
  return 1e-4;
}

/// Skew-symmetric matrix: hat(a) * b == a.cross(b).
template <typename S>
Matrix3<S> hat(const Vector3<S>& a) {
  Matrix3<S> m;
  m << S(0), -a.z(), a.y(), a.z(), S(0), -a.x(), -a.y(), a.x(), S(0);
  return m;
}

/// Inverse of hat: the vector of the skew-symmetric part of M, (M - M^T) / 2.
template <typename S>
Vector3<S> vee(const Matrix3<S>& M) {
  return Vector3<S>(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1)) * S(0.5);
}

/// The coefficients of Exp, Jl, Jl^-1 and of the SE(3) Jacobians, as functions of t^2:
///   a = sin t / t, b = (1 - cos t) / t^2, c = (t - sin t) / t^3,
///   d = (1 - (t/2) cot(t/2)) / t^2 (Jl^-1; needs t < 2 pi),
///   e = (1/2 - b) / t^2 = (t^2 + 2 cos t - 2) / (2 t^4),
///   f = (3 c - b) / (2 t^2) = (2 t - 3 sin t + t cos t) / (2 t^5)   (e, f: SE(3)'s Q, se3.hpp).
template <typename S>
struct SO3Coefficients {
  S a, b, c, d, e, f;
};

/// Coefficients at t^2 = theta2 (>= 0). Only the ones a caller needs are used; the compiler
/// drops the rest.
template <typename S>
SO3Coefficients<S> so3Coefficients(const S& theta2) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  SO3Coefficients<S> k;
  if constexpr (std::is_same_v<S, float>) {
    const SO3Coefficients<double> kd = so3Coefficients<double>(static_cast<double>(theta2));
    return {static_cast<float>(kd.a), static_cast<float>(kd.b), static_cast<float>(kd.c),
            static_cast<float>(kd.d), static_cast<float>(kd.e), static_cast<float>(kd.f)};
  }
  const S& t2 = theta2;
  if (t2 < S(smallAngleSquared<S>())) {
    k.a = S(1) - t2 / S(6) * (S(1) - t2 / S(20) * (S(1) - t2 / S(42)));
    k.b = S(0.5) * (S(1) - t2 / S(12) * (S(1) - t2 / S(30) * (S(1) - t2 / S(56))));
    k.c = (S(1) - t2 / S(20) * (S(1) - t2 / S(42) * (S(1) - t2 / S(72)))) / S(6);
    k.d = (S(1) + t2 / S(60) * (S(1) + t2 / S(42) * (S(1) + t2 / S(40)))) / S(12);
    k.e = (S(1) - t2 / S(30) * (S(1) - t2 / S(56) * (S(1) - t2 / S(90)))) / S(24);
    k.f = (S(1) - t2 / S(21) * (S(1) - t2 / S(48) * (S(1) - t2 / S(82.5)))) / S(120);
  } else {
    // Half-angle forms: 1 - cos t = 2 sin^2(t/2) keeps b accurate where cos t is near 1.
    const S t = sqrt(t2);
    const S sh = sin(t / S(2)), ch = cos(t / S(2));
    const S s = S(2) * sh * ch;
    k.a = s / t;
    k.b = S(2) * sh * sh / t2;
    k.c = (t - s) / (t2 * t);
    k.d = (S(1) - (t / S(2)) * ch / sh) / t2;
    k.e = (S(0.5) - k.b) / t2;
    k.f = (S(3) * k.c - k.b) / (S(2) * t2);
  }
  return k;
}

/// I + alpha hat(phi) + beta hat(phi)^2, written out (hat(phi)^2 = phi phi^T - |phi|^2 I).
template <typename S>
Matrix3<S> rodriguesForm(const Vector3<S>& phi, const S& alpha, const S& beta) {
  const S x = phi.x(), y = phi.y(), z = phi.z();
  const S bxy = beta * x * y, bxz = beta * x * z, byz = beta * y * z;
  Matrix3<S> M;
  M << S(1) - beta * (y * y + z * z), bxy - alpha * z, bxz + alpha * y,  //
      bxy + alpha * z, S(1) - beta * (x * x + z * z), byz - alpha * x,   //
      bxz - alpha * y, byz + alpha * x, S(1) - beta * (x * x + y * y);
  return M;
}

/// The two coefficients of Exp alone, a = sin t / t and b = (1 - cos t) / t^2 (the same values
/// as so3Coefficients; the control-loop paths, FK's Newton step and the strapdown step, need
/// nothing else).
template <typename S>
void so3ExpCoefficients(const S& t2, S* a, S* b) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if constexpr (std::is_same_v<S, float>) {
    double ad, bd;
    so3ExpCoefficients<double>(static_cast<double>(t2), &ad, &bd);
    *a = static_cast<float>(ad);
    *b = static_cast<float>(bd);
  } else if (t2 < S(smallAngleSquared<S>())) {
    *a = S(1) - t2 / S(6) * (S(1) - t2 / S(20) * (S(1) - t2 / S(42)));
    *b = S(0.5) * (S(1) - t2 / S(12) * (S(1) - t2 / S(30) * (S(1) - t2 / S(56))));
  } else {
    const S t = sqrt(t2);
    const S sh = sin(t / S(2)), ch = cos(t / S(2));
    *a = S(2) * sh * ch / t;
    *b = S(2) * sh * sh / t2;
  }
}

/// Right Jacobian of SO(3), Jr(phi) = Jl(-phi): Exp(phi + d) = Exp(phi) Exp(Jr(phi) d).
template <typename S>
Matrix3<S> rightJacobianSO3(const Vector3<S>& phi) {
  const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  return rodriguesForm<S>(phi, -k.b, k.c);
}

/// Left Jacobian of SO(3): Exp(phi + d) = Exp(Jl(phi) d) Exp(phi); also the V of SE(3)'s Exp.
template <typename S>
Matrix3<S> leftJacobianSO3(const Vector3<S>& phi) {
  const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  return rodriguesForm<S>(phi, k.b, k.c);
}

/// Jr(phi)^-1 (|phi| < 2 pi): Log(R Exp(d)) = Log(R) + Jr^-1(Log R) d.
template <typename S>
Matrix3<S> rightJacobianInverseSO3(const Vector3<S>& phi) {
  const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  return rodriguesForm<S>(phi, S(0.5), k.d);
}

/// Jl(phi)^-1 (|phi| < 2 pi): Log(Exp(d) R) = Log(R) + Jl^-1(Log R) d.
template <typename S>
Matrix3<S> leftJacobianInverseSO3(const Vector3<S>& phi) {
  const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  return rodriguesForm<S>(phi, S(-0.5), k.d);
}

/// Exp of SO(3): rotation vector phi [rad] to rotation matrix (Rodrigues), exact near 0.
/// J_R_phi (optional): Jr(phi), the right-perturbation Jacobian of the result.
template <typename S>
Matrix3<S> expSO3(const Vector3<S>& phi, Matrix3<S>* J_R_phi = nullptr) {
  if (J_R_phi != nullptr) {
    const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
    *J_R_phi = rodriguesForm<S>(phi, -k.b, k.c);
    return rodriguesForm<S>(phi, k.a, k.b);
  }
  S a, b;
  so3ExpCoefficients<S>(phi.squaredNorm(), &a, &b);
  return rodriguesForm<S>(phi, a, b);
}

/// Log of SO(3): rotation matrix (orthonormal) to rotation vector phi [rad] with |phi| <= pi,
/// accurate near 0 and near pi. J_phi_R (optional): Jr^-1(phi).
/// The quaternion (w, v) of R is formed up to a positive factor from the largest of
/// 1 + tr R, 1 + 2 R_ii - tr R (Shepperd), sign-fixed to w >= 0; then phi = 2 atan2(|v|, w) v / |v|.
template <typename S>
Vector3<S> logSO3(const Matrix3<S>& R, Matrix3<S>* J_phi_R = nullptr) {
  using std::atan2;
  using std::sqrt;
  const S tr = R(0, 0) + R(1, 1) + R(2, 2);
  S w;
  Vector3<S> v;
  if (tr >= R(0, 0) && tr >= R(1, 1) && tr >= R(2, 2)) {
    w = S(1) + tr;
    v << R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1);
  } else if (R(0, 0) >= R(1, 1) && R(0, 0) >= R(2, 2)) {
    w = R(2, 1) - R(1, 2);
    v << S(1) + S(2) * R(0, 0) - tr, R(0, 1) + R(1, 0), R(0, 2) + R(2, 0);
  } else if (R(1, 1) >= R(2, 2)) {
    w = R(0, 2) - R(2, 0);
    v << R(0, 1) + R(1, 0), S(1) + S(2) * R(1, 1) - tr, R(1, 2) + R(2, 1);
  } else {
    w = R(1, 0) - R(0, 1);
    v << R(0, 2) + R(2, 0), R(1, 2) + R(2, 1), S(1) + S(2) * R(2, 2) - tr;
  }
  if (w < S(0)) {
    w = -w;
    v = -v;
  }
  const S s2 = v.squaredNorm();
  const S w2 = w * w;
  Vector3<S> phi;
  // theta / |v| = 2 atan(|v| / w) / |v|: its series in r = |v|^2 / w^2 below (t^2 ~ 4 r),
  // exact to r^4 and free of sqrt at 0.
  if (s2 < S(smallAngleSquared<S>() / 4.0) * w2) {
    const S r = s2 / w2;
    phi = (S(2) / w * (S(1) - r / S(3) + r * r / S(5) - r * r * r / S(7))) * v;
  } else {
    const S s = sqrt(s2);
    phi = (S(2) * atan2(s, w) / s) * v;
  }
  if (J_phi_R != nullptr) *J_phi_R = rightJacobianInverseSO3<S>(phi);
  return phi;
}

}  // namespace hexapose::lie
