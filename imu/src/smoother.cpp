#include "hexapose/imu/smoother.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace hexapose::imu {

bool SmootherOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  auto pos = [](double v) { return v > 0.0 && std::isfinite(v); };
  auto nonneg = [](double v) { return v >= 0.0 && std::isfinite(v); };
  if (!pos(accel_noise_density)) return fail("accel_noise_density must be > 0");
  if (!nonneg(bias_random_walk)) return fail("bias_random_walk must be >= 0");
  if (!std::isfinite(initial_bias)) return fail("initial_bias must be finite");
  if (!pos(initial_bias_sigma)) return fail("initial_bias_sigma must be > 0");
  if (!pos(initial_position_sigma) || !pos(initial_velocity_sigma)) return fail("initial sigmas must be > 0");
  if (estimate_scale_factor && !pos(initial_scale_sigma)) return fail("initial_scale_sigma must be > 0");
  if (!nonneg(scale_random_walk)) return fail("scale_random_walk must be >= 0");
  if (!pos(zupt_sigma)) return fail("zupt_sigma must be > 0");
  if (!pos(encoder_sigma)) return fail("encoder_sigma must be > 0");
  if (!nonneg(encoder_compliance_hz)) return fail("encoder_compliance_hz must be >= 0");
  return true;
}

namespace {

template <int N>
struct Rts {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  // Transition and exact white-noise covariance of one step h with mean input u.
  // The white inputs enter through columns of the continuous system
  //   d/dt [x v b k] = [v, -b - u k, 0, 0] + [0, -w, w_b, w_k] (+ [0, u, 0, 0] as input),
  // so exp(A tau) maps a unit v-impulse to [tau, 1, 0, 0], a b-impulse to [-tau^2/2, -tau, 1, 0]
  // and a k-impulse to u [-tau^2/2, -tau, 0, 1/u]; Q = int_0^h sum_j q_j g_j g_j^T dtau.
  static void step(double h, double u, const SmootherOptions& o, Mat* F, Vec* g, Mat* Q) {
    F->setIdentity();
    (*F)(0, 1) = h;
    (*F)(0, 2) = -0.5 * h * h;
    (*F)(1, 2) = -h;
    g->setZero();
    (*g)(0) = 0.5 * h * h * u;
    (*g)(1) = h * u;
    const double qa = o.accel_noise_density * o.accel_noise_density;
    const double qb = o.bias_random_walk * o.bias_random_walk;
    const double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
    Q->setZero();
    (*Q)(0, 0) = qa * h3 / 3.0 + qb * h5 / 20.0;
    (*Q)(0, 1) = (*Q)(1, 0) = qa * h2 / 2.0 + qb * h4 / 8.0;
    (*Q)(1, 1) = qa * h + qb * h3 / 3.0;
    (*Q)(0, 2) = (*Q)(2, 0) = -qb * h3 / 6.0;
    (*Q)(1, 2) = (*Q)(2, 1) = -qb * h2 / 2.0;
    (*Q)(2, 2) = qb * h;
    if constexpr (N == 4) {
      (*F)(0, 3) = -0.5 * h * h * u;
      (*F)(1, 3) = -h * u;
      const double qk = o.scale_random_walk * o.scale_random_walk;
      (*Q)(0, 0) += qk * u * u * h5 / 20.0;
      (*Q)(0, 1) += qk * u * u * h4 / 8.0;
      (*Q)(1, 0) = (*Q)(0, 1);
      (*Q)(1, 1) += qk * u * u * h3 / 3.0;
      (*Q)(0, 3) = (*Q)(3, 0) = -qk * u * h3 / 6.0;
      (*Q)(1, 3) = (*Q)(3, 1) = -qk * u * h2 / 2.0;
      (*Q)(3, 3) = qk * h;
    }
  }

  // Scalar measurement z = H s + noise(r).
  static bool update(Vec* s, Mat* P, const Vec& H, double z, double r) {
    const Vec PH = (*P) * H;
    const double S = H.dot(PH) + r;
    if (!(S > 0.0) || !std::isfinite(S)) return false;
    const Vec K = PH / S;
    *s += K * (z - H.dot(*s));
    // Joseph form (I - K H) P (I - K H)^T + K r K^T keeps P symmetric and positive.
    const Mat IKH = Mat::Identity() - K * H.transpose();
    *P = IKH * (*P) * IKH.transpose() + r * K * K.transpose();
    return true;
  }

  static bool healthy(const Mat& P) {
    for (int i = 0; i < N; ++i)
      if (!(P(i, i) >= 0.0) || !std::isfinite(P(i, i))) return false;
    return P.allFinite();
  }

  static SmootherSummary run(const SmootherInput& in, const SmootherOptions& o, const SmootherOutput& out) {
    SmootherSummary sum;
    const std::size_t n = in.t.size();
    std::vector<Vec, Eigen::aligned_allocator<Vec>> sf(n), sp(n);
    std::vector<Mat, Eigen::aligned_allocator<Mat>> Pf(n), Pp(n), Fs(n);
    Vec s = Vec::Zero();
    s(2) = o.initial_bias;
    Mat P = Mat::Zero();
    P(0, 0) = o.initial_position_sigma * o.initial_position_sigma;
    P(1, 1) = o.initial_velocity_sigma * o.initial_velocity_sigma;
    P(2, 2) = o.initial_bias_sigma * o.initial_bias_sigma;
    if constexpr (N == 4) P(3, 3) = o.initial_scale_sigma * o.initial_scale_sigma;
    const double rz = o.zupt_sigma * o.zupt_sigma;
    const double re = o.encoder_sigma * o.encoder_sigma;
    Mat F, Q;
    Vec g;
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) {
        step(in.t[i] - in.t[i - 1], 0.5 * (in.a[i - 1] + in.a[i]), o, &F, &g, &Q);
        Fs[i - 1] = F;
        s = F * s + g;
        P = F * P * F.transpose() + Q;
        P = 0.5 * (P + P.transpose()).eval();
      }
      sp[i] = s;
      Pp[i] = P;
      bool good = true;
      if (!in.rest.empty() && in.rest[i] != 0) {
        good = good && update(&s, &P, Vec::Unit(1), 0.0, rz);
        ++sum.zupt_count;
      }
      if (!in.encoder.empty() && std::isfinite(in.encoder[i])) {
        // enc = x + c a, a = a_m - b - k a_m, c = 1/(2 pi f)^2: z = enc - c a_m = x - c b - c a_m k.
        Vec H = Vec::Unit(0);
        double z = in.encoder[i];
        if (o.encoder_compliance_hz > 0.0) {
          const double w = 2.0 * 3.14159265358979323846 * o.encoder_compliance_hz;
          const double c = 1.0 / (w * w);
          H(2) = -c;
          if constexpr (N == 4) H(3) = -c * in.a[i];
          z -= c * in.a[i];
        }
        good = good && update(&s, &P, H, z, re);
        ++sum.encoder_count;
      }
      if (!good || !healthy(P) || !s.allFinite()) {
        sum.status = SeriesStatus::Diverged;
        sum.index = i;
        return sum;
      }
      sf[i] = s;
      Pf[i] = P;
    }
    // Rauch-Tung-Striebel: C_i = Pf_i F_i^T Pp_{i+1}^{-1}, s_i = sf_i + C_i (s_{i+1} - sp_{i+1}).
    Vec ss = sf[n - 1];
    Mat Ps = Pf[n - 1];
    auto emit = [&](std::size_t i, const Vec& x, const Mat& Px) {
      out.x[i] = x(0);
      out.v[i] = x(1);
      double k = 0.0;
      if constexpr (N == 4) k = x(3);
      out.a[i] = in.a[i] - x(2) - k * in.a[i];
      if (!out.sigma_x.empty()) out.sigma_x[i] = std::sqrt(std::max(0.0, Px(0, 0)));
    };
    emit(n - 1, ss, Ps);
    sum.bias_end = ss(2);
    sum.final_position_sigma = std::sqrt(std::max(0.0, Ps(0, 0)));
    if constexpr (N == 4) sum.scale_factor = ss(3);
    for (std::size_t i = n - 1; i-- > 0;) {
      const Mat& Fi = Fs[i];
      const Eigen::LDLT<Mat> ldlt(Pp[i + 1]);
      if (ldlt.info() != Eigen::Success) {
        sum.status = SeriesStatus::Diverged;
        sum.index = i;
        return sum;
      }
      const Mat C = ldlt.solve(Fi * Pf[i]).transpose();
      ss = sf[i] + C * (ss - sp[i + 1]);
      Ps = Pf[i] + C * (Ps - Pp[i + 1]) * C.transpose();
      Ps = 0.5 * (Ps + Ps.transpose()).eval();
      if (!ss.allFinite() || !healthy(Ps)) {
        sum.status = SeriesStatus::Diverged;
        sum.index = i;
        return sum;
      }
      emit(i, ss, Ps);
    }
    sum.bias_start = ss(2);
    sum.status = SeriesStatus::Ok;
    return sum;
  }
};

}  // namespace

SmootherSummary smoothMotion(const SmootherInput& input, const SmootherOptions& options, const SmootherOutput& output) {
  SmootherSummary sum;
  if (!options.isValid(nullptr)) return sum;
  const std::size_t n = input.t.size();
  if (input.a.size() != n || (!input.rest.empty() && input.rest.size() != n) ||
      (!input.encoder.empty() && input.encoder.size() != n) || output.x.size() != n || output.v.size() != n ||
      output.a.size() != n || (!output.sigma_x.empty() && output.sigma_x.size() != n)) {
    sum.status = SeriesStatus::SizeMismatch;
    return sum;
  }
  const SeriesCheck check = validateSeries(input.t, input.a, 2);
  if (!check.ok()) {
    sum.status = check.status;
    sum.index = check.index;
    return sum;
  }
  for (std::size_t i = 0; i < input.encoder.size(); ++i) {
    if (std::isinf(input.encoder[i])) {
      sum.status = SeriesStatus::NonFinite;
      sum.index = i;
      return sum;
    }
  }
  return options.estimate_scale_factor ? Rts<4>::run(input, options, output) : Rts<3>::run(input, options, output);
}

}  // namespace hexapose::imu
