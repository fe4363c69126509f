#include "hexapose/fusion/card_pipeline.hpp"

#include <cmath>

#include "hexapose/imu/gravity.hpp"
#include "hexapose/imu/reconstruct.hpp"

namespace hexapose::fusion {

bool CardPipelineOptions::isValid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(initial_rest_s > 0.0) || !std::isfinite(initial_rest_s)) return fail("initial_rest_s must be > 0");
  if (!(still_position > 0.0) || !(still_rotation > 0.0)) return fail("still_position and still_rotation must be > 0");
  if (!(settle_s >= 0.0) || !std::isfinite(settle_s)) return fail("settle_s must be >= 0");
  if (bias_given && !(bias.b_a.allFinite() && bias.b_g.allFinite())) return fail("the given bias must be finite");
  return true;
}

namespace {

CardPipelineResult failed(CardPipelineStatus status, std::string message) {
  CardPipelineResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

/// Move windows [begin, end] (inclusive) from the commanded poses: from the last still sample
/// before a move to settle samples after its command ends; overlapping windows merge.
std::vector<std::size_t> moveWindows(std::span<const imu::ImuSample> imu, std::span<const Pose> commanded,
                                     const CardPipelineOptions& o) {
  const std::size_t n = commanded.size();
  std::vector<std::size_t> w;
  std::size_t k = 1;
  while (k < n) {
    const Vec6 d = poseError(commanded[k - 1], commanded[k]);
    const bool moving =
        d.head<3>().norm() > o.still_position || d.tail<3>().norm() > o.still_rotation || !commanded[k].allFinite();
    if (!moving) {
      ++k;
      continue;
    }
    std::size_t last = k;  // last moving sample of this move
    std::size_t j = k + 1;
    for (; j < n; ++j) {
      const Vec6 dj = poseError(commanded[j - 1], commanded[j]);
      const bool mj =
          dj.head<3>().norm() > o.still_position || dj.tail<3>().norm() > o.still_rotation || !commanded[j].allFinite();
      if (mj) {
        last = j;
      } else if (imu[j].t - imu[last].t > o.settle_s) {
        break;
      }
    }
    std::size_t end = last;
    while (end + 1 < n && imu[end + 1].t - imu[last].t <= o.settle_s) ++end;
    const std::size_t begin = k - 1;
    if (!w.empty() && begin <= w.back()) {
      w.back() = end;
    } else {
      w.push_back(begin);
      w.push_back(end);
    }
    k = end + 1;
  }
  return w;
}

}  // namespace

CardPipelineResult cardPipeline(const Geometry& geometry, std::span<const imu::ImuSample> imu,
                                std::span<const StrutLengths> encoders, std::span<const Pose> T_b_p_commanded,
                                const CardPipelineOptions& options) {
  std::string why;
  if (!options.isValid(&why)) return failed(CardPipelineStatus::InvalidOptions, "card pipeline options: " + why);
  const std::size_t n = imu.size();
  if (encoders.size() != n || T_b_p_commanded.size() != n) {
    return failed(CardPipelineStatus::SizeMismatch, "imu, encoders and commanded poses differ in length");
  }
  if (n < 3) return failed(CardPipelineStatus::TooShort, "fewer than 3 samples");
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(imu[k].t) || !imu[k].f_i.allFinite() || !imu[k].w_i.allFinite()) {
      return failed(CardPipelineStatus::NonFinite, "non-finite IMU sample " + std::to_string(k));
    }
    if (k > 0 && !(imu[k].t > imu[k - 1].t)) {
      return failed(CardPipelineStatus::BadTime, "IMU time not increasing at sample " + std::to_string(k));
    }
  }
  if (imu[n - 1].t - imu[0].t < options.initial_rest_s) {
    return failed(CardPipelineStatus::TooShort, "record shorter than the initial rest");
  }
  const Vec3 g_b =
      imu::gravityInBase(geometry.site.latitude_rad, geometry.site.height_m, geometry.R_level_b, geometry.site.gravity);
  CardPipelineResult r;
  Pose T_b_p0;
  const FkSummary fk0 = forwardKinematics(geometry, encoders[0], geometry.T_b_p_home, &T_b_p0, options.fk);
  if (!fk0.converged()) {
    return failed(CardPipelineStatus::StartFkFailed,
                  std::string("FK of the first encoder sample: ") + toString(fk0.status));
  }
  const Pose T_b_i0 = T_b_p0 * geometry.T_p_i;
  const Pose T_i_p = geometry.T_p_i.inverse();

  // --- 2. per-axis bias: the zero-input record's, or the first rest's mean
  if (options.bias_given) {
    r.bias = options.bias;
  } else {
    Vec3 f = Vec3::Zero(), w = Vec3::Zero();
    int m = 0;
    for (std::size_t k = 0; k < n && imu[k].t - imu[0].t <= options.initial_rest_s; ++k, ++m) {
      f += imu[k].f_i;
      w += imu[k].w_i;
    }
    r.bias.b_g = w / m;
    r.bias.b_a = f / m - T_b_i0.R.transpose() * (-g_b);
  }

  // --- 3. strapdown over the whole record
  std::vector<imu::NavState> nav(n);
  nav[0].t = imu[0].t;
  nav[0].R_b_i = T_b_i0.R;
  nav[0].p_b_i = T_b_i0.p;
  for (std::size_t k = 1; k < n; ++k) {
    const imu::StrapdownStatus s = imu::strapdownStep(nav[k - 1], imu[k - 1], imu[k], g_b, &nav[k], r.bias);
    if (s != imu::StrapdownStatus::Ok) {
      const auto status =
          s == imu::StrapdownStatus::BadTimeStep ? CardPipelineStatus::BadTime : CardPipelineStatus::NonFinite;
      return failed(status, std::string("strapdown at sample ") + std::to_string(k) + ": " + imu::toString(s));
    }
  }

  // --- 4.-5. move windows, eqs. (8)-(9) per base axis on position and attitude drift
  r.windows = moveWindows(imu, T_b_p_commanded, options);
  std::vector<Mat3> R_c(n);
  std::vector<Vec3> p_c(n);
  Mat3 R_hold = T_b_i0.R;
  Vec3 p_hold = T_b_i0.p;
  std::size_t k = 0;
  std::vector<double> t, v, x, v_out, x_out;
  for (std::size_t wi = 0; wi <= r.windows.size(); wi += 2) {
    const std::size_t begin = wi < r.windows.size() ? r.windows[wi] : n;
    for (; k < begin; ++k) {  // rest: held
      R_c[k] = R_hold;
      p_c[k] = p_hold;
    }
    if (wi >= r.windows.size()) break;
    const std::size_t end = r.windows[wi + 1];
    const std::size_t m = end - begin + 1;
    t.resize(m), v.resize(m), x.resize(m), v_out.resize(m), x_out.resize(m);
    for (std::size_t j = 0; j < m; ++j) t[j] = imu[begin + j].t;
    const Mat3 R_b = nav[begin].R_b_i;
    std::vector<Vec3> dp(m, Vec3::Zero()), dphi(m, Vec3::Zero());
    bool ok = m >= 3;
    for (int axis = 0; axis < 3 && ok; ++axis) {
      for (std::size_t j = 0; j < m; ++j) {
        v[j] = nav[begin + j].v_b_i[axis];
        x[j] = nav[begin + j].p_b_i[axis] - nav[begin].p_b_i[axis];
      }
      ok = imu::reconstructLinear(t, v, x, 0, m - 1, v_out, x_out).ok();
      for (std::size_t j = 0; j < m && ok; ++j) dp[j][axis] = x_out[j];
      for (std::size_t j = 0; j < m; ++j) {
        const Mat3& R = nav[begin + j].R_b_i;
        v[j] = (R * (imu[begin + j].w_i - r.bias.b_g))[axis];
        x[j] = logSO3(R * R_b.transpose())[axis];
      }
      ok = ok && imu::reconstructLinear(t, v, x, 0, m - 1, v_out, x_out).ok();
      for (std::size_t j = 0; j < m && ok; ++j) dphi[j][axis] = x_out[j];
    }
    for (std::size_t j = 0; j < m; ++j, ++k) {
      if (ok) {
        R_c[k] = expSO3(dphi[j]) * R_hold;
        p_c[k] = p_hold + dp[j];
      } else {  // too short a window: the plain strapdown, moved to the held pose
        R_c[k] = nav[k].R_b_i * R_b.transpose() * R_hold;
        p_c[k] = p_hold + nav[k].p_b_i - nav[begin].p_b_i;
      }
    }
    R_hold = R_c[end];
    p_hold = p_c[end];
  }

  // --- 6. the reconstructed pose seeds the Newton FK of the encoder lengths
  r.T_b_p_seed.resize(n);
  r.T_b_p.resize(n);
  r.T_b_p_raw.resize(n);
  Pose previous = T_b_p0;
  long iterations = 0;
  for (std::size_t j = 0; j < n; ++j) {
    r.T_b_p_seed[j] = Pose{R_c[j], p_c[j]} * T_i_p;
    r.T_b_p_raw[j] = Pose{nav[j].R_b_i, nav[j].p_b_i} * T_i_p;
    Pose T;
    FkSummary fk = forwardKinematics(geometry, encoders[j], r.T_b_p_seed[j], &T, options.fk);
    iterations += fk.iterations;
    if (!fk.converged() || !T.allFinite()) {
      ++r.fk_fallbacks;
      fk = forwardKinematics(geometry, encoders[j], previous, &T, options.fk);
      if (!fk.converged() || !T.allFinite()) T = previous;
    }
    r.T_b_p[j] = T;
    previous = T;
  }
  r.mean_fk_iterations = static_cast<double>(iterations) / static_cast<double>(n);
  r.status = CardPipelineStatus::Ok;
  return r;
}

}  // namespace hexapose::fusion
