#pragma once
/// The residuals of identify.hpp, templated on the scalar for Ceres autodiff and evaluated
/// with double by synthesizeRecord (so the forward model and the fit are one code).
#include <ceres/jet.h>
#include <ceres/rotation.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "hexapose/kinematics/pose.hpp"
#include "hexapose/kinematics/types.hpp"

namespace hexapose::commission::detail {

/// What the residuals need of one sample, precomputed from the commanded motion.
struct Sample {
  double t = 0.0;
  Vec6 observed = Vec6::Zero();   ///< z + sag - l_c [m]
  Mat66 J = Mat66::Zero();        ///< d l / d xi at the commanded pose
  Mat66 A = Mat66::Zero();        ///< J^-T
  Vec3 f_c = Vec3::Zero();        ///< R_c^T (a_c - g_b), commanded specific force at the origin of p [m/s^2]
  Vec3 w_c = Vec3::Zero();        ///< commanded rate in p [rad/s]
  Vec3 dw_c = Vec3::Zero();       ///< [rad/s^2]
  Vec6 side = Vec6::Zero();       ///< side of the play s_k in [-1, 1]
  Vec6 untouched = Vec6::Zero();  ///< 1 while the motor has not yet reached a flank of the play (unknown start)
  Vec6 load_rate = Vec6::Zero();  ///< d/dt of J^-T (load / m), from the measured IMU [m/s^3]
  Vec6 motor = Vec6::Zero();      ///< l_c + sag, where the play runs [m]
  /// The encoder side of the play (motor + play offset, playSides' hysteresis): what the counts
  /// quantise; its travel decorrelates the quantisation error (IdentifyOptions::encoder_resolution) [m]
  Vec6 play_position = Vec6::Zero();
  /// Per strut 1 / sqrt(N) on each of N samples with the same reading at the same commanded
  /// length (prepare): one quantisation error for all of them, so they weigh as one reading.
  Vec6 encoder_weight = Vec6::Ones();
  // The commanded motion through the IMU's band limit (FilteredImuResidual only).
  Vec3 f_cf = Vec3::Zero(), w_cf = Vec3::Zero(), dw_cf = Vec3::Zero();
};

inline double scalarOf(double x) { return x; }
template <typename T, int N>
double scalarOf(const ceres::Jet<T, N>& x) {
  return x.a;
}

template <typename T>
using V3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using V6 = Eigen::Matrix<T, 6, 1>;

/// A constant (double) matrix times a scalar-T vector, without lifting the constants to T.
template <typename T, int R, int C>
Eigen::Matrix<T, R, 1> mulConst(const Eigen::Matrix<double, R, C>& M, const Eigen::Matrix<T, C, 1>& x) {
  Eigen::Matrix<T, R, 1> y;
  for (int r = 0; r < R; ++r) {
    y[r] = M(r, 0) * x[0];
    for (int c = 1; c < C; ++c) y[r] += M(r, c) * x[c];
  }
  return y;
}

/// Uniform cubic B-spline basis at u in [0, 1] and its first two derivatives (per unit u).
template <typename T>
void basis(const T& u, T b[4], T db[4], T ddb[4]) {
  const T u2 = u * u, u3 = u2 * u, v = T(1.0) - u;
  b[0] = v * v * v / 6.0;
  b[1] = (3.0 * u3 - 6.0 * u2 + 4.0) / 6.0;
  b[2] = (-3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0) / 6.0;
  b[3] = u3 / 6.0;
  db[0] = -0.5 * v * v;
  db[1] = 0.5 * (3.0 * u2 - 4.0 * u);
  db[2] = 0.5 * (-3.0 * u2 + 2.0 * u + 1.0);
  db[3] = 0.5 * u2;
  ddb[0] = v;
  ddb[1] = 3.0 * u - 2.0;
  ddb[2] = -3.0 * u + 1.0;
  ddb[3] = u;
}

/// The true motion in p from the commanded one and the deviation (identify.hpp, first order).
template <typename T>
struct Motion {
  V3<T> f_p, w_p, dw_p;  ///< specific force at the origin of p, rate, angular acceleration (in p)
  V6<T> delta;           ///< (rho, phi)
};

/// The motion from the deviation and its derivatives (d, d', d'') and the commanded motion.
template <typename T>
Motion<T> motionFrom(const V6<T>& d, const V6<T>& dd, const V6<T>& ddd, const V3<T>& f_c, const V3<T>& w_c,
                     const V3<T>& dw_c) {
  const V3<T> rho = d.template head<3>(), phi = d.template tail<3>();
  const V3<T> drho = dd.template head<3>(), dphi = dd.template tail<3>();
  const V3<T> ddrho = ddd.template head<3>(), ddphi = ddd.template tail<3>();
  const V3<T> a = f_c + ddrho + 2.0 * w_c.cross(drho) + dw_c.cross(rho) + w_c.cross(w_c.cross(rho));
  Motion<T> m;
  m.f_p = a - phi.cross(a);
  m.w_p = w_c - phi.cross(w_c) + dphi;
  m.dw_p = dw_c - phi.cross(dw_c) - dphi.cross(w_c) + ddphi;
  m.delta = d;
  return m;
}

/// The commanded motion at sample i of the poses T (uniform at dt): acceleration of p's origin
/// in b, rate and angular acceleration in p.
struct CommandedMotion {
  Vec3 a_b = Vec3::Zero(), w_p = Vec3::Zero(), dw_p = Vec3::Zero();
};

/// Fourth-order differences: in the chart of sample i's own attitude, theta_j = Log(R_i^T
/// R_i+j), R(t_i + s) = R_i Exp(theta(s)) gives w = theta'(0) and dw = theta''(0) (J_r(0) = I
/// and its rate times theta'(0) vanishes), the five-point stencils of theta and of p. A
/// second-order difference errs by dt^2 x'''' / 12 on the acceleration (dt^2 w'' / 6 on the
/// rate); integrated twice into the deviation the IMU residuals fit, that error is shaped like
/// the commanded acceleration, so like the strut flex, and biased the compliance by dt^2 / 12
/// over m / k (2 % at 1 kHz on the machine-tool hexapod) and the inertia over mass by tens of %.
/// Three-point next to the ends, one-sided at them (a record starts and ends at rest).
inline CommandedMotion commandedMotion(const std::vector<Pose>& T, size_t i, double dt) {
  const size_t n = T.size();
  CommandedMotion c;
  auto theta = [&](size_t j) { return logSO3(T[i].R.transpose() * T[j].R); };
  if (i >= 2 && i + 2 < n) {
    const Vec3 m2 = theta(i - 2), m1 = theta(i - 1), p1 = theta(i + 1), p2 = theta(i + 2);
    c.w_p = (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * dt);
    c.dw_p = (-m2 + 16.0 * m1 + 16.0 * p1 - p2) / (12.0 * dt * dt);
    c.a_b = (-T[i - 2].p + 16.0 * T[i - 1].p - 30.0 * T[i].p + 16.0 * T[i + 1].p - T[i + 2].p) / (12.0 * dt * dt);
  } else if (i >= 1 && i + 1 < n) {
    const Vec3 m1 = theta(i - 1), p1 = theta(i + 1);
    c.w_p = (p1 - m1) / (2.0 * dt);
    c.dw_p = (p1 + m1) / (dt * dt);
    c.a_b = (T[i - 1].p - 2.0 * T[i].p + T[i + 1].p) / (dt * dt);
  } else if (n >= 2) {
    c.w_p = i == 0 ? Vec3(theta(1) / dt) : Vec3(-theta(n - 2) / dt);
  }
  return c;
}

/// The commanded sample i at or before x = (te - t_first) / dt of a uniform series of n >= 2
/// samples, kept so that i + 1 is a sample too (te past either end extrapolates).
inline size_t sampleBefore(double x, size_t n) {
  const size_t i = x <= 0.0 ? 0 : static_cast<size_t>(std::floor(x));
  return i + 1 >= n ? n - 2 : i;
}

/// Sample i + j - 1 of n (j = 0..3: the four samples around [i, i + 1]), clamped to the record.
inline size_t stencilSample(size_t i, int j, size_t n) {
  const long k = static_cast<long>(i) + j - 1;
  return static_cast<size_t>(std::clamp(k, 0L, static_cast<long>(n) - 1));
}

/// Cubic (four-point Lagrange) interpolation weights over samples i - 1 .. i + 2 at the
/// fraction a of [i, i + 1], and optionally their derivatives d/da. The commanded motion is
/// interpolated by a cubic, not a line, between its samples: a line errs by -a (1 - a) dt^2 x'' / 2,
/// and that error, integrated twice into the deviation the IMU residuals fit, has the shape of
/// the commanded acceleration, so of the strut flex: it biased the compliance by
/// a (1 - a) dt^2 / 2 over m / k (about 3 % for the 0.35 ms IMU lag at 1 kHz). The cubic errs
/// by O(dt^4) times the fourth derivative.
template <typename T>
void cubicWeights(const T& a, T w[4], double* dw = nullptr) {
  const T am = a - 1.0, ap = a + 1.0, a2 = a - 2.0;
  w[0] = -a * am * a2 / 6.0;
  w[1] = ap * am * a2 / 2.0;
  w[2] = -ap * a * a2 / 2.0;
  w[3] = ap * a * am / 6.0;
  if (dw != nullptr) {
    const double x = scalarOf(a), x2 = x * x;
    dw[0] = -(3.0 * x2 - 6.0 * x + 2.0) / 6.0;
    dw[1] = (3.0 * x2 - 4.0 * x - 1.0) / 2.0;
    dw[2] = -(3.0 * x2 - 2.0 * x - 2.0) / 2.0;
    dw[3] = (3.0 * x2 - 1.0) / 6.0;
  }
}

/// The commanded motion at te, cubic between the samples of `cmd` (n of them, uniform at dt
/// from t_first; cubicWeights): specific force, rate and angular acceleration, as commanded
/// (f_c, w_c, dw_c) or through the IMU's band limit (band_limited: f_cf, w_cf, dw_cf).
template <typename T>
void commandedMotionAt(const Sample* cmd, size_t n, double t_first, double dt, const T& te, bool band_limited,
                       V3<T>* f_c, V3<T>* w_c, V3<T>* dw_c) {
  using Field = Vec3 Sample::*;
  static constexpr Field kFields[2][3] = {{&Sample::f_c, &Sample::w_c, &Sample::dw_c},
                                          {&Sample::f_cf, &Sample::w_cf, &Sample::dw_cf}};
  const size_t i = sampleBefore((scalarOf(te) - t_first) / dt, n);
  const T a = (te - t_first) / dt - static_cast<double>(i);
  T wt[4];
  cubicWeights(a, wt);
  V3<T>* const out[3] = {f_c, w_c, dw_c};
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) (*out[j])[k] = T(0.0);
    for (int q = 0; q < 4; ++q) {
      const Vec3& y = cmd[stencilSample(i, q, n)].*kFields[band_limited][j];
      for (int k = 0; k < 3; ++k) (*out[j])[k] += wt[q] * y[k];
    }
  }
}

/// delta, delta', delta'' from four control points at u, spacing h.
template <typename T, typename U>
void deviationAt(const T* const c[4], const U& u, double h, V6<T>* d, V6<T>* dd, V6<T>* ddd) {
  U b[4], db[4], ddb[4];
  basis(u, b, db, ddb);
  d->setZero();
  dd->setZero();
  ddd->setZero();
  for (int m = 0; m < 4; ++m) {
    const Eigen::Map<const V6<T>> cm(c[m]);
    *d += b[m] * cm;
    *dd += (db[m] / h) * cm;
    *ddd += (ddb[m] / (h * h)) * cm;
  }
}

/// The motion with the commanded f_c, w_c, dw_c (already at the right time) and the deviation
/// of four control points at u, spacing h (deviationAt).
template <typename T, typename U>
Motion<T> motionAt(const T* const c[4], const U& u, double h, const V3<T>& f_c, const V3<T>& w_c, const V3<T>& dw_c) {
  V6<T> d, dd, ddd;
  deviationAt(c, u, h, &d, &dd, &ddd);
  return motionFrom(d, dd, ddd, f_c, w_c, dw_c);
}

/// The IMU's residuals (3 accelerometer, 3 gyro, in sigmas) from the motion of p: the
/// specific force at the lever arm r, into the nominal IMU axes (R_i_p), through the mount
/// rotation theta, the scale/misalignment S (column-major, as MachineModel holds it) and the bias.
template <typename T>
bool imuResiduals(const Motion<T>& m, const T* lever, const T* mount, const T* Sa, const T* ba, const T* Sg,
                  const T* bg, const Mat3& R_i_p, const Vec3& f_meas, const Vec3& w_meas, const Vec3& inv_sigma_f,
                  const Vec3& inv_sigma_w, T* out) {
  const V3<T> r(lever[0], lever[1], lever[2]);
  const V3<T> f_r = m.f_p + m.dw_p.cross(r) + m.w_p.cross(m.w_p.cross(r));
  const V3<T> f_n = mulConst(R_i_p, f_r);
  const V3<T> w_n = mulConst(R_i_p, m.w_p);
  const T minus_theta[3] = {-mount[0], -mount[1], -mount[2]};
  V3<T> f_m, w_m;
  ceres::AngleAxisRotatePoint(minus_theta, f_n.data(), f_m.data());
  ceres::AngleAxisRotatePoint(minus_theta, w_n.data(), w_m.data());
  // S stored column-major (Eigen), as MachineModel holds it.
  const Eigen::Map<const Eigen::Matrix<T, 3, 3>> S_a(Sa), S_g(Sg);
  const V3<T> f_pred = f_m + S_a * f_m + V3<T>(ba[0], ba[1], ba[2]);
  const V3<T> w_pred = w_m + S_g * w_m + V3<T>(bg[0], bg[1], bg[2]);
  for (int k = 0; k < 3; ++k) {
    out[k] = (T(f_meas[k]) - f_pred[k]) * inv_sigma_f[k];
    out[3 + k] = (T(w_meas[k]) - w_pred[k]) * inv_sigma_w[k];
  }
  return true;
}

/// Encoder residual of one sample (6 values, in sigmas): z + sag - l_c = J delta + flex + play.
/// The flex load (machine_model.hpp) takes the motion of the commanded pose plus the deviation
/// with the deviation's angular acceleration phi'' left out (dw_p = dw_c - phi x dw_c - phi' x
/// w_c): phi'' is the gyro's white noise differentiated through the 2 ms spline (about 1 rad/s^2
/// per sample with the MEMS gyro), and as a regressor of the inertia over mass and the centre
/// of mass it diluted them towards zero (errors in variables: inertia_over_mass[2] 0.007 m^2
/// against 0.058 on the 60 s commissioning, the CoM's x and y near 0). What it leaves out, the
/// flex of the platform's rotational ringing, is below 40 nm RMS on the machine-tool plant
/// (tests/commission: Identify.FlexModelMatchesThePlant), against 0.29 um encoder noise.
struct EncoderResidual {
  const Sample* s;
  double h, u, inv_sigma;
  bool angular_acceleration = false;  ///< phi'' in the load (IdentifyOptions::load_angular_acceleration)
  Vec6 weight = Vec6::Ones();         ///< per strut, on top of inv_sigma (Sample::encoder_weight)

  template <typename T>
  bool operator()(const T* const c0, const T* const c1, const T* const c2, const T* const c3, const T* const mk,
                  const T* const G, const T* const cg, const T* const tau, const T* const backlash,
                  const T* const initial, T* out) const {
    const T* const c[4] = {c0, c1, c2, c3};
    V6<T> d, dd, ddd;
    deviationAt(c, u, h, &d, &dd, &ddd);
    if (!angular_acceleration) ddd.template tail<3>().setZero();  // no phi'' in the load (EncoderResidual)
    const Motion<T> m =
        motionFrom(d, dd, ddd, s->f_c.cast<T>().eval(), s->w_c.cast<T>().eval(), s->dw_c.cast<T>().eval());
    const V3<T> r(cg[0], cg[1], cg[2]);
    const V3<T> g(G[0], G[1], G[2]);
    const V3<T> f_cg = m.f_p + m.dw_p.cross(r) + m.w_p.cross(m.w_p.cross(r));
    V6<T> w;
    w.template head<3>() = f_cg;
    w.template tail<3>() = r.cross(f_cg) + g.cwiseProduct(m.dw_p) + m.w_p.cross(g.cwiseProduct(m.w_p));
    const V6<T> f_over_m = mulConst(s->A, w);
    const V6<T> l_dev = mulConst(s->J, m.delta);
    for (int k = 0; k < 6; ++k) {
      const T flex = mk[k] * (f_over_m[k] - tau[k] * s->load_rate[k]);
      const T play = s->untouched[k] > 0.0 ? initial[k] : 0.5 * backlash[k] * s->side[k];
      out[k] = (T(s->observed[k]) - l_dev[k] - flex - play) * (inv_sigma * weight[k]);
    }
    return true;
  }
};

/// IMU residual of one sample (3 accelerometer, 3 gyro values, in sigmas). The motion is
/// taken at t - time_offset - filter_delay (BandLimitModel::GroupDelay): the spline over the
/// window of two segments c0..c4 starting at knot j (t0 + j h), the commanded motion cubic
/// between its samples (`cmd` the whole series, uniform at dt from t_first).
struct ImuResidual {
  const Sample* cmd;
  size_t n;
  double t_first, dt;
  double t, filter_delay, window_start, h;
  Vec3 f_meas, w_meas;
  Mat3 R_i_p;  ///< nominal R_p_i^T
  Vec3 inv_sigma_f, inv_sigma_w;

  template <typename T>
  bool operator()(const T* const c0, const T* const c1, const T* const c2, const T* const c3, const T* const c4,
                  const T* const ba, const T* const Sa, const T* const bg, const T* const Sg, const T* const mount,
                  const T* const lever, const T* const offset, T* out) const {
    const T te = T(t - filter_delay) - offset[0];
    V3<T> f_c, w_c, dw_c;
    commandedMotionAt(cmd, n, t_first, dt, te, false, &f_c, &w_c, &dw_c);
    // Spline: the segment of the window that holds te (the polynomial is extended past it).
    const T sw = (te - window_start) / h;
    const int seg = scalarOf(sw) < 1.0 ? 0 : 1;
    const T* const all[5] = {c0, c1, c2, c3, c4};
    const T* const c[4] = {all[seg], all[seg + 1], all[seg + 2], all[seg + 3]};
    const T u = sw - static_cast<double>(seg);
    const Motion<T> m = motionAt(c, u, h, f_c, w_c, dw_c);
    return imuResiduals(m, lever, mount, Sa, ba, Sg, bg, R_i_p, f_meas, w_meas, inv_sigma_f, inv_sigma_w, out);
  }
};

/// IMU residual through the sensor's band limit: the prediction is the filter's impulse
/// response h (per sample) applied to the motion at t - m dt - time_offset, m = 0..M. The
/// calibration (linear, bias with unit DC gain) commutes with the filter; the deviation is
/// linear in the control points, so its filtered value is a filtered basis over the window;
/// the products of the (slow) commanded rates with the (small) deviation are filtered as
/// products of filtered factors, as is the w x (w x r) term. Parameters: K control points
/// from knot `window_first`, then b_a, S_a, b_g, S_g, mount, lever arm, time offset.
struct FilteredImuResidual {
  const Sample* cmd;
  size_t n;
  double t_first, dt;
  double t, window_start, h;
  int K;
  const std::vector<double>* filter;
  Vec3 f_meas, w_meas;
  Mat3 R_i_p;
  Vec3 inv_sigma_f, inv_sigma_w;

  template <typename T>
  bool operator()(T const* const* p, T* out) const {
    const T* const ba = p[K];
    const T* const Sa = p[K + 1];
    const T* const bg = p[K + 2];
    const T* const Sg = p[K + 3];
    const T* const mount = p[K + 4];
    const T* const lever = p[K + 5];
    const T* const offset = p[K + 6];
    const T te = T(t) - offset[0];
    // the filtered commanded motion (precomputed on the grid) at te
    V3<T> f_c, w_c, dw_c;
    commandedMotionAt(cmd, n, t_first, dt, te, true, &f_c, &w_c, &dw_c);
    // Filtered deviation.
    V6<T> d = V6<T>::Zero(), dd = V6<T>::Zero(), ddd = V6<T>::Zero();
    const std::vector<double>& hm = *filter;
    for (size_t m = 0; m < hm.size(); ++m) {
      const T sm = (te - static_cast<double>(m) * dt - window_start) / h;
      const int seg = std::clamp(static_cast<int>(std::floor(scalarOf(sm))), 0, K - 4);
      const T u = sm - static_cast<double>(seg);
      T b[4], db[4], ddb[4];
      basis(u, b, db, ddb);
      for (int q = 0; q < 4; ++q) {
        const Eigen::Map<const V6<T>> cq(p[seg + q]);
        d += (hm[m] * b[q]) * cq;
        dd += (hm[m] / h * db[q]) * cq;
        ddd += (hm[m] / (h * h) * ddb[q]) * cq;
      }
    }
    const Motion<T> mo = motionFrom(d, dd, ddd, f_c, w_c, dw_c);
    return imuResiduals(mo, lever, mount, Sa, ba, Sg, bg, R_i_p, f_meas, w_meas, inv_sigma_f, inv_sigma_w, out);
  }
};

}  // namespace hexapose::commission::detail

namespace hexapose::commission::detail {

/// EncoderResidual with its Jacobians: by hand where the residual is linear (the deviation's
/// J delta, the per-strut m/k, damping and play), by a 24-dimensional Jet only for the load
/// over mass (through delta, delta', delta'' and G, p_p_cg), then chained through the spline
/// basis. The same value as EncoderResidual (tests/commission compares the Jacobians with
/// autodiff); about three times cheaper than autodiff over all 54 parameters.
class EncoderCost : public ceres::SizedCostFunction<6, 6, 6, 6, 6, 6, 3, 3, 6, 6, 6> {
 public:
  explicit EncoderCost(const EncoderResidual& r) : r_(r) {}
  bool Evaluate(double const* const* p, double* out, double** jac) const override {
    using J = ceres::Jet<double, 24>;
    const Sample& s = *r_.s;
    double b[4], db[4], ddb[4];
    basis(r_.u, b, db, ddb);
    Vec6 d = Vec6::Zero(), dd = Vec6::Zero(), ddd = Vec6::Zero();
    for (int m = 0; m < 4; ++m) {
      const Eigen::Map<const Vec6> c(p[m]);
      d += b[m] * c;
      dd += (db[m] / r_.h) * c;
      ddd += (ddb[m] / (r_.h * r_.h)) * c;
    }
    V6<J> dJ, ddJ, dddJ;
    for (int k = 0; k < 6; ++k) {
      dJ[k] = J(d[k], k);
      ddJ[k] = J(dd[k], 6 + k);
      dddJ[k] = k < 3 || r_.angular_acceleration ? J(ddd[k], 12 + k) : J(0.0);  // phi'' (EncoderResidual)
    }
    const double *mk = p[4], *G = p[5], *cg = p[6], *tau = p[7], *backlash = p[8], *initial = p[9];
    const Motion<J> m =
        motionFrom(dJ, ddJ, dddJ, s.f_c.cast<J>().eval(), s.w_c.cast<J>().eval(), s.dw_c.cast<J>().eval());
    const V3<J> r(J(cg[0], 21), J(cg[1], 22), J(cg[2], 23));
    const V3<J> g(J(G[0], 18), J(G[1], 19), J(G[2], 20));
    const V3<J> f_cg = m.f_p + m.dw_p.cross(r) + m.w_p.cross(m.w_p.cross(r));
    V6<J> w;
    w.template head<3>() = f_cg;
    w.template tail<3>() = r.cross(f_cg) + g.cwiseProduct(m.dw_p) + m.w_p.cross(g.cwiseProduct(m.w_p));
    const V6<J> F = mulConst(s.A, w);
    const Vec6 l_dev = s.J * d;
    for (int k = 0; k < 6; ++k) {
      const double inv = r_.inv_sigma * r_.weight[k];
      const double load = F[k].a - tau[k] * s.load_rate[k];
      const bool untouched = s.untouched[k] > 0.0;
      const double play = untouched ? initial[k] : 0.5 * backlash[k] * s.side[k];
      out[k] = (s.observed[k] - l_dev[k] - mk[k] * load - play) * inv;
      if (jac == nullptr) continue;
      for (int q = 0; q < 4; ++q) {
        if (jac[q] == nullptr) continue;
        const double wb = b[q], wd = db[q] / r_.h, wdd = ddb[q] / (r_.h * r_.h);
        for (int j = 0; j < 6; ++j)
          jac[q][6 * k + j] =
              -(wb * s.J(k, j) + mk[k] * (wb * F[k].v[j] + wd * F[k].v[6 + j] + wdd * F[k].v[12 + j])) * inv;
      }
      for (int blk : {4, 7, 8, 9})
        if (jac[blk] != nullptr)
          for (int j = 0; j < 6; ++j) jac[blk][6 * k + j] = 0.0;
      if (jac[4] != nullptr) jac[4][6 * k + k] = -load * inv;
      if (jac[7] != nullptr) jac[7][6 * k + k] = mk[k] * s.load_rate[k] * inv;
      if (jac[8] != nullptr) jac[8][6 * k + k] = untouched ? 0.0 : -0.5 * s.side[k] * inv;
      if (jac[9] != nullptr) jac[9][6 * k + k] = untouched ? -inv : 0.0;
      for (int j = 0; j < 3; ++j) {
        if (jac[5] != nullptr) jac[5][3 * k + j] = -mk[k] * F[k].v[18 + j] * inv;
        if (jac[6] != nullptr) jac[6][3 * k + j] = -mk[k] * F[k].v[21 + j] * inv;
      }
    }
    return true;
  }

 private:
  EncoderResidual r_;
};

/// The Jet over ImuCost's and FilteredImuCost's 25 slots (0..17 delta, delta', delta'' and 18
/// the time offset, seeded by the caller; 19..21 the lever arm and 22..24 the mount rotation,
/// seeded here) from the commanded motion and the deviation through the calibration: the
/// residuals `out`; with `jac`, the Jacobians of the calibration blocks p[base .. base + 6]
/// (b_a, S_a, b_g, S_g, mount, lever arm, time offset) and in *D_out the residuals' derivative
/// by the slots (for the control points' chain).
using ImuJet = ceres::Jet<double, 25>;
inline void imuCalibrationTail(const V3<ImuJet>& f_c, const V3<ImuJet>& w_c, const V3<ImuJet>& dw_c,
                               const V6<ImuJet>& dJ, const V6<ImuJet>& ddJ, const V6<ImuJet>& dddJ,
                               double const* const* p, int base, const Mat3& R_i_p, const Vec3& f_meas,
                               const Vec3& w_meas, const Vec3& inv_sigma_f, const Vec3& inv_sigma_w, double* out,
                               double** jac, Eigen::Matrix<double, 6, 25>* D_out) {
  using J = ImuJet;
  const double *ba = p[base], *Sa = p[base + 1], *bg = p[base + 2], *Sg = p[base + 3], *mount = p[base + 4],
               *lever = p[base + 5];
  const Motion<J> m = motionFrom(dJ, ddJ, dddJ, f_c, w_c, dw_c);
  const V3<J> r(J(lever[0], 19), J(lever[1], 20), J(lever[2], 21));
  const V3<J> f_r = m.f_p + m.dw_p.cross(r) + m.w_p.cross(m.w_p.cross(r));
  const V3<J> f_n = mulConst(R_i_p, f_r);
  const V3<J> w_n = mulConst(R_i_p, m.w_p);
  const J minus_theta[3] = {J(-mount[0], 22), J(-mount[1], 23), J(-mount[2], 24)};
  V3<J> f_m, w_m;
  ceres::AngleAxisRotatePoint(minus_theta, f_n.data(), f_m.data());
  ceres::AngleAxisRotatePoint(minus_theta, w_n.data(), w_m.data());
  const Eigen::Map<const Mat3> S_a(Sa), S_g(Sg);
  Vec3 fm, wm;
  for (int k = 0; k < 3; ++k) {
    fm[k] = f_m[k].a;
    wm[k] = w_m[k].a;
  }
  Eigen::Matrix<double, 3, 25> Df, Dw;
  for (int k = 0; k < 3; ++k) {
    Df.row(k) = f_m[k].v.transpose();
    Dw.row(k) = w_m[k].v.transpose();
  }
  // The mount slots were seeded with d(-theta): flip them to d/d theta.
  Df.rightCols<3>() *= -1.0;
  Dw.rightCols<3>() *= -1.0;
  Eigen::Matrix<double, 6, 25> D;  // d(prediction)/d(slots)
  D.topRows<3>() = (Mat3::Identity() + S_a) * Df;
  D.bottomRows<3>() = (Mat3::Identity() + S_g) * Dw;
  const Vec3 f_pred = fm + S_a * fm + Eigen::Map<const Vec3>(ba);
  const Vec3 w_pred = wm + S_g * wm + Eigen::Map<const Vec3>(bg);
  Eigen::Matrix<double, 6, 1> inv;
  inv << inv_sigma_f, inv_sigma_w;
  for (int k = 0; k < 3; ++k) {
    out[k] = (f_meas[k] - f_pred[k]) * inv[k];
    out[3 + k] = (w_meas[k] - w_pred[k]) * inv[3 + k];
  }
  if (jac == nullptr) return;
  auto fill = [&](int blk, int col0, int cols) {
    if (jac[blk] == nullptr) return;
    for (int row = 0; row < 6; ++row)
      for (int c = 0; c < cols; ++c) jac[blk][row * cols + c] = -D(row, col0 + c) * inv[row];
  };
  fill(base + 6, 18, 1);
  fill(base + 5, 19, 3);
  fill(base + 4, 22, 3);
  for (int blk : {base, base + 2}) {
    if (jac[blk] == nullptr) continue;
    const int row0 = blk == base ? 0 : 3;
    Eigen::Map<Eigen::Matrix<double, 6, 3, Eigen::RowMajor>> Jb(jac[blk]);
    Jb.setZero();
    for (int k = 0; k < 3; ++k) Jb(row0 + k, k) = -inv[row0 + k];
  }
  for (int blk : {base + 1, base + 3}) {
    if (jac[blk] == nullptr) continue;
    const int row0 = blk == base + 1 ? 0 : 3;
    const Vec3& x_m = blk == base + 1 ? fm : wm;
    Eigen::Map<Eigen::Matrix<double, 6, 9, Eigen::RowMajor>> JS(jac[blk]);
    JS.setZero();
    // S column-major: entry (row k, col c) at k + 3 c multiplies x_m[c] into row k.
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) JS(row0 + k, k + 3 * c) = -x_m[c] * inv[row0 + k];
  }
  *D_out = -(inv.asDiagonal() * D);
}

/// The commanded motion at time x_time (cubic between the samples of `cmd`; Sample::f_c, w_c,
/// dw_c or with `filtered` f_cf, w_cf, dw_cf) as Jets whose slot 18 is d/d time offset (x_time
/// = t - ... - offset).
inline void commandedJet(const Sample* cmd, size_t n, double t_first, double dt, double x_time, bool filtered,
                         V3<ImuJet>* f_c, V3<ImuJet>* w_c, V3<ImuJet>* dw_c) {
  const double x = (x_time - t_first) / dt;
  const size_t i = sampleBefore(x, n);
  double wt[4], dwt[4];
  cubicWeights(x - static_cast<double>(i), wt, dwt);
  for (int k = 0; k < 3; ++k) (*f_c)[k] = (*w_c)[k] = (*dw_c)[k] = ImuJet(0.0);
  for (int q = 0; q < 4; ++q) {  // d x_time / d offset = -1
    const Sample& sq = cmd[stencilSample(i, q, n)];
    const Vec3& sf = filtered ? sq.f_cf : sq.f_c;
    const Vec3& sw = filtered ? sq.w_cf : sq.w_c;
    const Vec3& sdw = filtered ? sq.dw_cf : sq.dw_c;
    for (int k = 0; k < 3; ++k) {
      (*f_c)[k].a += wt[q] * sf[k];
      (*f_c)[k].v[18] -= dwt[q] * sf[k] / dt;
      (*w_c)[k].a += wt[q] * sw[k];
      (*w_c)[k].v[18] -= dwt[q] * sw[k] / dt;
      (*dw_c)[k].a += wt[q] * sdw[k];
      (*dw_c)[k].v[18] -= dwt[q] * sdw[k] / dt;
    }
  }
}

/// delta, delta', delta'' as Jets over slots 0..17, slot 18 their derivative by the time
/// offset (minus the next time derivative; dddd = delta''').
inline void deviationJets(const Vec6& d, const Vec6& dd, const Vec6& ddd, const Vec6& dddd, V6<ImuJet>* dJ,
                          V6<ImuJet>* ddJ, V6<ImuJet>* dddJ) {
  for (int k = 0; k < 6; ++k) {
    (*dJ)[k] = ImuJet(d[k], k);
    (*dJ)[k].v[18] = -dd[k];
    (*ddJ)[k] = ImuJet(dd[k], 6 + k);
    (*ddJ)[k].v[18] = -ddd[k];
    (*dddJ)[k] = ImuJet(ddd[k], 12 + k);
    (*dddJ)[k].v[18] = -dddd[k];
  }
}

/// ImuResidual with its Jacobians: a 25-dimensional Jet through (delta, delta', delta'',
/// time offset, lever arm, mount rotation) up to the motion in the sensor's axes, by hand
/// through the linear calibration (S, b) and the spline basis. The time offset moves both the
/// commanded motion (linear between samples) and the spline (its next derivative).
class ImuCost : public ceres::SizedCostFunction<6, 6, 6, 6, 6, 6, 3, 9, 3, 9, 3, 3, 1> {
 public:
  explicit ImuCost(const ImuResidual& r) : r_(r) {}
  bool Evaluate(double const* const* p, double* out, double** jac) const override {
    using J = ImuJet;
    const double* offset = p[11];
    const double te = r_.t - r_.filter_delay - offset[0];
    V3<J> f_c, w_c, dw_c;
    commandedJet(r_.cmd, r_.n, r_.t_first, r_.dt, te, false, &f_c, &w_c, &dw_c);
    const double sw = (te - r_.window_start) / r_.h;
    const int seg = sw < 1.0 ? 0 : 1;
    const double u = sw - static_cast<double>(seg);
    double b[4], db[4], ddb[4];
    basis(u, b, db, ddb);
    const double dddb[4] = {-1.0, 3.0, -3.0, 1.0};
    const double h = r_.h, h2 = h * h, h3 = h2 * h;
    Vec6 d = Vec6::Zero(), dd = Vec6::Zero(), ddd = Vec6::Zero(), dddd = Vec6::Zero();
    for (int m = 0; m < 4; ++m) {
      const Eigen::Map<const Vec6> c(p[seg + m]);
      d += b[m] * c;
      dd += (db[m] / h) * c;
      ddd += (ddb[m] / h2) * c;
      dddd += (dddb[m] / h3) * c;
    }
    V6<J> dJ, ddJ, dddJ;
    deviationJets(d, dd, ddd, dddd, &dJ, &ddJ, &dddJ);
    Eigen::Matrix<double, 6, 25> D;
    imuCalibrationTail(f_c, w_c, dw_c, dJ, ddJ, dddJ, p, 5, r_.R_i_p, r_.f_meas, r_.w_meas, r_.inv_sigma_f,
                       r_.inv_sigma_w, out, jac, &D);
    if (jac == nullptr) return true;
    for (int q = 0; q < 5; ++q) {
      if (jac[q] == nullptr) continue;
      const int mm = q - seg;
      Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> Jq(jac[q]);
      if (mm < 0 || mm > 3) {
        Jq.setZero();
        continue;
      }
      Jq = b[mm] * D.middleCols<6>(0) + (db[mm] / h) * D.middleCols<6>(6) + (ddb[mm] / h2) * D.middleCols<6>(12);
    }
    return true;
  }

 private:
  ImuResidual r_;
};

/// FilteredImuResidual with its Jacobians, as ImuCost: the filtered deviation is linear in the
/// K control points with one scalar weight per point for delta, delta', delta'' (the taps'
/// h_m times the basis at t - m dt - time offset), so one 25-dimensional Jet runs through the
/// motion and the chain to the control points is by hand. The same value as
/// FilteredImuResidual (tests/commission compares the Jacobians with its autodiff); several
/// times cheaper than DynamicAutoDiffCostFunction over its 6 K + 31 parameters.
class FilteredImuCost : public ceres::CostFunction {
 public:
  explicit FilteredImuCost(const FilteredImuResidual& r) : r_(r) {
    for (int q = 0; q < r.K; ++q) mutable_parameter_block_sizes()->push_back(6);
    for (int size : {3, 9, 3, 9, 3, 3, 1}) mutable_parameter_block_sizes()->push_back(size);
    set_num_residuals(6);
  }
  bool Evaluate(double const* const* p, double* out, double** jac) const override {
    using J = ImuJet;
    const int K = r_.K;
    const double te = r_.t - p[K + 6][0];
    V3<J> f_c, w_c, dw_c;
    commandedJet(r_.cmd, r_.n, r_.t_first, r_.dt, te, true, &f_c, &w_c, &dw_c);
    // Per control point: the weights of delta, delta', delta'' and delta''' (d/dt of delta'').
    std::vector<double> weights(4 * static_cast<size_t>(K), 0.0);
    double *w0 = weights.data(), *w1 = w0 + K, *w2 = w1 + K, *w3 = w2 + K;
    const double h = r_.h, h2 = h * h, h3 = h2 * h;
    const double dddb[4] = {-1.0, 3.0, -3.0, 1.0};
    const std::vector<double>& hm = *r_.filter;
    for (size_t m = 0; m < hm.size(); ++m) {
      const double sm = (te - static_cast<double>(m) * r_.dt - r_.window_start) / h;
      const int seg = std::clamp(static_cast<int>(std::floor(sm)), 0, K - 4);
      double b[4], db[4], ddb[4];
      basis(sm - static_cast<double>(seg), b, db, ddb);
      for (int q = 0; q < 4; ++q) {
        w0[seg + q] += hm[m] * b[q];
        w1[seg + q] += hm[m] * db[q] / h;
        w2[seg + q] += hm[m] * ddb[q] / h2;
        w3[seg + q] += hm[m] * dddb[q] / h3;
      }
    }
    Vec6 d = Vec6::Zero(), dd = Vec6::Zero(), ddd = Vec6::Zero(), dddd = Vec6::Zero();
    for (int q = 0; q < K; ++q) {
      const Eigen::Map<const Vec6> c(p[q]);
      d += w0[q] * c;
      dd += w1[q] * c;
      ddd += w2[q] * c;
      dddd += w3[q] * c;
    }
    V6<J> dJ, ddJ, dddJ;
    deviationJets(d, dd, ddd, dddd, &dJ, &ddJ, &dddJ);
    Eigen::Matrix<double, 6, 25> D;
    imuCalibrationTail(f_c, w_c, dw_c, dJ, ddJ, dddJ, p, K, r_.R_i_p, r_.f_meas, r_.w_meas, r_.inv_sigma_f,
                       r_.inv_sigma_w, out, jac, &D);
    if (jac == nullptr) return true;
    for (int q = 0; q < K; ++q) {
      if (jac[q] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> Jq(jac[q]);
      Jq = w0[q] * D.middleCols<6>(0) + w1[q] * D.middleCols<6>(6) + w2[q] * D.middleCols<6>(12);
    }
    return true;
  }

 private:
  FilteredImuResidual r_;
};

}  // namespace hexapose::commission::detail
