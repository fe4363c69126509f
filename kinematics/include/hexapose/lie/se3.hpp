#pragma once
/// SE(3): rigid motions, header-only and templated on the scalar (so3.hpp states the tangent
/// convention; it is the same here). Eigen only.
///
/// A tangent vector is xi = (rho, phi) in R^6, translation part rho [m] first, rotation
/// vector phi [rad] second (Sophus' and Barfoot's order), and
///   Exp(xi) = (Exp_SO3(phi), Jl(phi) rho),  T (+) d = T Exp(d)  (right perturbation).
/// Left Jacobian (Barfoot, "State Estimation for Robotics", eq. 7.85-7.86), K = hat(phi),
/// P = hat(rho), t = |phi|, coefficients c, e, f of so3.hpp:
///   Jl(xi) = [ Jl(phi)  Q(xi)   ]     Q = P/2 + c (K P + P K + K P K)
///            [ 0        Jl(phi) ]          + e (K K P + P K K - 3 K P K) + f (K P K K + K K P K)
/// and the right one Jr(xi) = Jl(-xi). Their inverses are block-triangular:
///   Jl(xi)^-1 = [ Jl^-1  -Jl^-1 Q Jl^-1 ; 0  Jl^-1 ].
/// The adjoint, T Exp(xi) T^-1 = Exp(Ad(T) xi), is [ R  hat(p) R ; 0  R ].
#include "hexapose/lie/so3.hpp"

namespace hexapose::lie {

/// A rigid motion T_a_c: x_a = R x_c + p (p [m]).
template <typename S>
struct SE3 {
  Matrix3<S> R = Matrix3<S>::Identity();
  Vector3<S> p = Vector3<S>::Zero();

  static SE3 identity() { return {}; }
  Vector3<S> act(const Vector3<S>& x_c) const { return R * x_c + p; }
  SE3 inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
  SE3 operator*(const SE3& T_c_d) const { return {R * T_c_d.R, R * T_c_d.p + p}; }
};

/// [ D  U ; 0  D ]: the shape of SE(3)'s adjoint and of its Jacobians and their inverses.
template <typename S>
Matrix6<S> blockUpperTriangular(const Matrix3<S>& D, const Matrix3<S>& U) {
  Matrix6<S> M;
  M.template topLeftCorner<3, 3>() = D;
  M.template topRightCorner<3, 3>() = U;
  M.template bottomLeftCorner<3, 3>().setZero();
  M.template bottomRightCorner<3, 3>() = D;
  return M;
}

/// Ad(T) for xi = (rho, phi): T Exp(xi) T^-1 = Exp(Ad(T) xi).
template <typename S>
Matrix6<S> adjointSE3(const SE3<S>& T) {
  return blockUpperTriangular<S>(T.R, hat<S>(T.p) * T.R);
}

/// Barfoot's Q(rho, phi), the upper-right block of the left Jacobian of SE(3).
template <typename S>
Matrix3<S> se3LeftQ(const Vector3<S>& rho, const Vector3<S>& phi) {
  const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  const Matrix3<S> K = hat<S>(phi), P = hat<S>(rho);
  const Matrix3<S> KP = K * P, PK = P * K, KPK = KP * K;
  const Matrix3<S> KKP = K * KP, PKK = PK * K;
  return S(0.5) * P + k.c * (KP + PK + KPK) + k.e * (KKP + PKK - S(3) * KPK) + k.f * (KPK * K + K * KPK);
}

/// Left Jacobian of SE(3): Exp(xi + d) = Exp(Jl(xi) d) Exp(xi).
template <typename S>
Matrix6<S> leftJacobianSE3(const Vector6<S>& xi) {
  const Vector3<S> rho = xi.template head<3>(), phi = xi.template tail<3>();
  return blockUpperTriangular<S>(leftJacobianSO3<S>(phi), se3LeftQ<S>(rho, phi));
}

/// Right Jacobian of SE(3), Jr(xi) = Jl(-xi): Exp(xi + d) = Exp(xi) Exp(Jr(xi) d).
template <typename S>
Matrix6<S> rightJacobianSE3(const Vector6<S>& xi) {
  return leftJacobianSE3<S>(Vector6<S>(-xi));
}

/// Jl(xi)^-1 (|phi| < 2 pi): Log(Exp(d) T) = Log(T) + Jl^-1(Log T) d.
template <typename S>
Matrix6<S> leftJacobianInverseSE3(const Vector6<S>& xi) {
  const Vector3<S> rho = xi.template head<3>(), phi = xi.template tail<3>();
  const Matrix3<S> Jli = leftJacobianInverseSO3<S>(phi);
  return blockUpperTriangular<S>(Jli, Matrix3<S>(-(Jli * se3LeftQ<S>(rho, phi) * Jli)));
}

/// Jr(xi)^-1 = Jl(-xi)^-1 (|phi| < 2 pi): Log(T Exp(d)) = Log(T) + Jr^-1(Log T) d.
template <typename S>
Matrix6<S> rightJacobianInverseSE3(const Vector6<S>& xi) {
  return leftJacobianInverseSE3<S>(Vector6<S>(-xi));
}

/// Exp of SE(3): xi = (rho [m], phi [rad]) to (Exp_SO3(phi), Jl(phi) rho).
/// J_T_xi (optional): Jr(xi), the right-perturbation Jacobian of the result.
template <typename S>
SE3<S> expSE3(const Vector6<S>& xi, Matrix6<S>* J_T_xi = nullptr) {
  const Vector3<S> rho = xi.template head<3>(), phi = xi.template tail<3>();
  const SO3Coefficients<S> k = so3Coefficients<S>(phi.squaredNorm());
  SE3<S> T;
  T.R = rodriguesForm<S>(phi, k.a, k.b);
  T.p = rodriguesForm<S>(phi, k.b, k.c) * rho;
  if (J_T_xi != nullptr) *J_T_xi = rightJacobianSE3<S>(xi);
  return T;
}

/// Log of SE(3) (|phi| <= pi): (Jl(phi)^-1 p, Log_SO3(R)). J_xi_T (optional): Jr(xi)^-1.
template <typename S>
Vector6<S> logSE3(const SE3<S>& T, Matrix6<S>* J_xi_T = nullptr) {
  const Vector3<S> phi = logSO3<S>(T.R);
  Vector6<S> xi;
  xi.template head<3>() = leftJacobianInverseSO3<S>(phi) * T.p;
  xi.template tail<3>() = phi;
  if (J_xi_T != nullptr) *J_xi_T = rightJacobianInverseSE3<S>(xi);
  return xi;
}

}  // namespace hexapose::lie
