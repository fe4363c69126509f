#include "hexapose/fusion/correction_law.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>

#include <Eigen/LU>

#include "hexapose/core/option_checks.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::fusion {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

using Complex = std::complex<double>;

/// The two feedback terms of C at angular frequency w [rad/s], as defined in the header.
void controllerTerms(const CorrectionLawOptions& o, double w, Complex* integral, Complex* damping) {
  const double T = o.sample_period;
  const Complex z = std::exp(Complex(0.0, w * T));
  const Complex s(0.0, w);
  *integral = o.integral_gain * T * z / (z - 1.0);
  const double w_h = kTwoPi * o.damping_highpass_hz;
  *damping = o.damping_gain * s * s / (s + w_h);
}

/// L(jw) for one mode: controller, hook delay, zero-order hold, servo, strut mode, estimator.
Complex loopGain(const LoopPlant& p, const CorrectionLawOptions& o, double w, double w_n, double zeta,
                 bool* damping_dominates = nullptr) {
  const double T = p.sample_period;
  const Complex s(0.0, w);
  Complex c_i, c_d;
  controllerTerms(o, w, &c_i, &c_d);
  if (damping_dominates != nullptr) *damping_dominates = std::abs(c_d) > std::abs(c_i);
  const Complex delay = std::exp(Complex(0.0, -w * T));
  const Complex zoh = w * T > 1e-12 ? (1.0 - std::exp(-s * T)) / (s * T) : Complex(1.0);
  const double w_s = kTwoPi * p.servo_bandwidth_hz;
  const Complex servo = w_s / (s + w_s);
  const Complex mode = (2.0 * zeta * w_n * s + w_n * w_n) / (s * s + 2.0 * zeta * w_n * s + w_n * w_n);
  Complex estimator(1.0);
  if (p.estimator_bandwidth_hz > 0.0) {
    const double w_e = kTwoPi * p.estimator_bandwidth_hz;
    estimator = w_e / (s + w_e);
  }
  return (c_i + c_d) * delay * zoh * servo * mode * estimator;
}

/// Three times the model's 1-sigma of a common factor on all struts' mass_over_stiffness
/// (weighted least squares of one factor from six independent estimates), capped at 0.9. A
/// strut whose sigma is 0 is known exactly, and so is the factor: 0 (the model trusted).
double modelComplianceTolerance(const StrutFlexModel& flex, const MachineModelSigma& sigma) noexcept {
  double information = 0.0;
  for (int k = 0; k < 6; ++k) {
    if (!(flex.mass_over_stiffness[k] > 0.0)) continue;
    if (!(sigma.mass_over_stiffness[k] > 0.0)) return 0.0;  // a strut known exactly fixes the factor
    const double r = flex.mass_over_stiffness[k] / sigma.mass_over_stiffness[k];
    information += r * r;
  }
  if (!(information > 0.0)) return 0.0;
  return std::min(3.0 / std::sqrt(information), 0.9);
}

}  // namespace

bool robustStaticSag(const Mat66& J, const Vec3& p_p_tcp, const StrutLengths& F, const StrutLengths& S, double t,
                     StaticSagSplit* out) noexcept {
  const Eigen::PartialPivLU<Mat66> lu(J);
  if (!(lu.rcond() > 1e-12)) return false;
  auto tcp = [&](const StrutLengths& lengths) {
    const Vec6 xi = lu.solve(lengths);  // (rho, phi): J xi = lengths
    return Vec3(xi.head<3>() + xi.tail<3>().cross(p_p_tcp));
  };
  const Vec3 e_S = tcp(S);
  const double s2 = e_S.squaredNorm();
  if (!(s2 > 0.0)) {  // no sag feed-forward: nothing for a scale error to flip
    *out = {F, 0.0, 0.0};
    return F.allFinite();
  }
  const double beta = tcp(F).dot(e_S) / s2;
  const double lo = beta / (1.0 + t) - 1.0, hi = beta / (1.0 - t) - 1.0;
  const double c = lo > 0.0 ? lo : (hi < 0.0 ? hi : 0.0);
  *out = {F - beta * S + c * S, beta, c};
  return out->correction.allFinite();
}

bool CorrectionLawOptions::isValid(std::string* why) const {
  return HEXAPOSE_OPTION_POSITIVE(sample_period) && HEXAPOSE_OPTION_POSITIVE(servo_bandwidth_hz) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(integral_gain) && HEXAPOSE_OPTION_NON_NEGATIVE(integral_deadband) &&
         HEXAPOSE_OPTION_IN_RANGE(compliance_tolerance, -std::numeric_limits<double>::infinity(), 1.0,
                                  "below 1 (negative: from the model's sigma)") &&
         HEXAPOSE_OPTION_NON_NEGATIVE(damping_gain) && HEXAPOSE_OPTION_POSITIVE(damping_highpass_hz) &&
         HEXAPOSE_OPTION_POSITIVE(max_correction) && HEXAPOSE_OPTION_POSITIVE(max_correction_rate);
}

CorrectionLaw::CorrectionLaw(const Geometry& geometry, const MachineModel& model, const Vec3& g_b,
                             const CorrectionLawOptions& options)
    : geometry_(geometry), model_(model), g_b_(g_b), options_(options) {
  requireValid(options, "CorrectionLawOptions");
  requireValid(model, "MachineModel");
  tolerance_ = options.compliance_tolerance >= 0.0 ? options.compliance_tolerance
                                                   : modelComplianceTolerance(model.flex, model.sigma);
}

void CorrectionLaw::reset(const Pose& T_b_p_commanded) {
  for (Pose& T : history_) T = T_b_p_commanded;
  last_ff_raw_.setZero();
  last_flex_.setZero();
  integral_.setZero();
  last_rate_error_.setZero();
  highpassed_rate_.setZero();
  last_correction_.setZero();
  cycles_ = 0;
  initialised_ = true;
}

CorrectionStatus CorrectionLaw::step(const CorrectionInput& in, CorrectionOutput* out) noexcept {
  if (!initialised_) return CorrectionStatus::NotInitialised;
  const bool inputs_finite = in.T_b_p_commanded.R.allFinite() && in.T_b_p_commanded.p.allFinite() &&
                             in.xi_error.allFinite() && in.xi_error_rate.allFinite();
  if (!inputs_finite) {
    out->correction = last_correction_;
    return CorrectionStatus::NonFinite;
  }
  const double T = options_.sample_period;
  CorrectionStatus status = CorrectionStatus::Ok;

  history_[0] = history_[1];
  history_[1] = history_[2];
  history_[2] = in.T_b_p_commanded;
  ++cycles_;

  // 1. Feed-forward at the middle sample (k-1), where the central differences are centred.
  out->feed_forward.setZero();
  if (options_.feed_forward && model_.flex.enabled()) {
    const Pose& T0 = history_[0];
    const Pose& T1 = history_[1];
    const Pose& T2 = history_[2];
    const Vec3 a_b = (T2.p - 2.0 * T1.p + T0.p) / (T * T);
    const Vec3 phi_01 = logSO3(T0.R.transpose() * T1.R) / T;  // body rate at k - 1.5
    const Vec3 phi_12 = logSO3(T1.R.transpose() * T2.R) / T;  // body rate at k - 0.5
    const Vec3 w_p = 0.5 * (phi_01 + phi_12);
    const Vec3 dw_p = (phi_12 - phi_01) / T;
    Mat66 J;
    inverseKinematics(geometry_, T1, nullptr, &J);
    const PlatformLoad load = platformLoadFromImu(T1.R.transpose() * a_b, w_p, dw_p, Vec3::Zero(), model_.flex.p_p_cg);
    StrutLengths flex, flex_g = StrutLengths::Zero();
    bool ok = strutFlex(model_.flex, J, load, &flex);
    StaticSagSplit split;  // zero without static_sag_correction
    if (options_.static_sag_correction) {
      // strutFlex is linear in the specific force: the weight's flex adds to the inertial one.
      const PlatformLoad weight = platformLoadFromImu(Vec3(T1.R.transpose() * -g_b_), Vec3::Zero(), Vec3::Zero(),
                                                      Vec3::Zero(), model_.flex.p_p_cg);
      StrutLengths sag;
      ok = ok && strutFlex(model_.flex, J, weight, &flex_g) && sagFeedForward(model_.sag, T1, J, g_b_, &sag) &&
           robustStaticSag(J, geometry_.p_p_tcp, flex_g, sag, tolerance_, &split);
    }
    out->sag_ratio = split.sag_ratio;
    out->static_sag = ok ? split.correction : StrutLengths::Zero();
    if (!ok) {
      status = CorrectionStatus::Singular;
    } else {
      // Spring-damper lag x + tau x' = F / k of the whole flex (inertial and weight), then the
      // lead over servo, hook and differences; the weight's flex itself enters as the robust
      // static correction u = F_perp + c S (header), not as F - S.
      const StrutLengths flex_all = flex + flex_g;
      const StrutLengths flex_rate = cycles_ > 1 ? StrutLengths((flex_all - last_flex_) / T) : StrutLengths::Zero();
      const StrutLengths raw = flex + out->static_sag - model_.flex.damping_time.cwiseProduct(flex_rate);
      const double t_lead = 1.0 / (kTwoPi * options_.servo_bandwidth_hz) + 2.5 * T;
      const StrutLengths raw_rate = cycles_ > 1 ? StrutLengths((raw - last_ff_raw_) / T) : StrutLengths::Zero();
      out->feed_forward = raw + t_lead * raw_rate;
      last_flex_ = flex_all;
      last_ff_raw_ = raw;
    }
  }

  // 2. and 3. Feedback on the fused error, at the current commanded pose.
  Mat66 J_now;
  inverseKinematics(geometry_, in.T_b_p_commanded, nullptr, &J_now);
  out->strut_error = J_now * in.xi_error;
  if (in.estimate_valid) {
    const StrutLengths excess =
        (out->strut_error.cwiseAbs().array() - options_.integral_deadband).cwiseMax(0.0).matrix();
    integral_ -= options_.integral_gain * T * out->strut_error.cwiseSign().cwiseProduct(excess);
    integral_ = integral_.cwiseMax(-options_.max_correction).cwiseMin(options_.max_correction);
    const StrutLengths rate_error = J_now * in.xi_error_rate;
    const double tau_h = 1.0 / (kTwoPi * options_.damping_highpass_hz);
    const double alpha = tau_h / (tau_h + T);
    highpassed_rate_ = alpha * (highpassed_rate_ + rate_error - last_rate_error_);
    last_rate_error_ = rate_error;
  } else if (status == CorrectionStatus::Ok) {
    status = CorrectionStatus::IntegratorHeld;
  }
  out->integral = integral_;
  out->damping = -options_.damping_gain * highpassed_rate_;

  // Clamp, then rate-limit against the last applied correction.
  const StrutLengths wanted = out->feed_forward + out->integral + out->damping;
  StrutLengths u = wanted.cwiseMax(-options_.max_correction).cwiseMin(options_.max_correction);
  const double max_step = options_.max_correction_rate * T;
  u = u.cwiseMax(last_correction_ - StrutLengths::Constant(max_step))
          .cwiseMin(last_correction_ + StrutLengths::Constant(max_step));
  if (!(u.array() == wanted.array()).all() && status == CorrectionStatus::Ok) status = CorrectionStatus::Limited;
  last_correction_ = u;
  out->correction = u;
  return status;
}

LoopMargins loopMargins(const LoopPlant& plant, const CorrectionLawOptions& options) {
  LoopMargins m;
  m.gain_margin_db = std::numeric_limits<double>::infinity();
  m.phase_margin_deg = std::numeric_limits<double>::infinity();
  if (options.integral_gain == 0.0 && options.damping_gain == 0.0) return m;
  const double f_nyquist = 0.5 / plant.sample_period;
  constexpr int kPoints = 4000;
  const double f_lo = 1e-3, ratio = std::pow(0.999 * f_nyquist / f_lo, 1.0 / (kPoints - 1));
  for (int mode = 0; mode < 6; ++mode) {
    const double w_n = kTwoPi * plant.mode_hz[mode];
    const double zeta = plant.damping_ratio[mode];
    double mag_prev = 0.0, phase_prev = 0.0;
    int gain_crossovers = 0;
    for (int i = 0; i < kPoints; ++i) {
      const double f = f_lo * std::pow(ratio, i);
      bool damping_dominates = false;
      const Complex L = loopGain(plant, options, kTwoPi * f, w_n, zeta, &damping_dominates);
      const double mag = std::abs(L);
      double phase = std::arg(L) * 180.0 / std::numbers::pi;
      if (i > 0) {
        while (phase - phase_prev > 180.0) phase -= 360.0;  // unwrap
        while (phase - phase_prev < -180.0) phase += 360.0;
        // Gain crossover: |L| passes 1.
        if ((mag_prev - 1.0) * (mag - 1.0) <= 0.0 && mag_prev != mag) {
          double pm = 180.0 + phase;
          pm = pm - 360.0 * std::floor((pm + 180.0) / 360.0);  // into [-180, 180)
          // The first crossover (the integrator's) counts with its sign; where a resonance
          // lifts |L| above 1 again, the margin is the angular distance of L from -1.
          if (gain_crossovers++ > 0) pm = std::abs(pm);
          if (pm < m.phase_margin_deg) {
            m.phase_margin_deg = pm;
            m.phase_margin_hz = f;
          }
        }
        // Phase crossover: the phase passes -180 (mod 360).
        const double k_prev = std::floor((phase_prev + 180.0) / 360.0);
        const double k_now = std::floor((phase + 180.0) / 360.0);
        if (k_prev != k_now) {
          const double gm = -20.0 * std::log10(mag);
          if (gm < m.gain_margin_db) {
            m.gain_margin_db = gm;
            m.gain_margin_hz = f;
            m.gain_margin_mode = mode;
            m.gain_margin_from_damping = damping_dominates;
          }
        }
      }
      mag_prev = mag;
      phase_prev = phase;
    }
  }
  return m;
}

bool checkLoop(const LoopPlant& plant, const CorrectionLawOptions& options, double min_gain_margin_db,
               double min_phase_margin_deg, LoopMargins* margins, std::string* why) {
  const LoopMargins m = loopMargins(plant, options);
  if (margins != nullptr) *margins = m;
  char text[320];
  if (m.gain_margin_db < min_gain_margin_db) {
    const bool damping = m.gain_margin_from_damping;
    std::snprintf(text, sizeof text,
                  "%s %.4g %s leaves a gain margin of %.1f dB at %.1f Hz (structural mode %d at %.1f Hz), below the "
                  "required %.1f dB: lower it",
                  damping ? "damping_gain" : "integral_gain", damping ? options.damping_gain : options.integral_gain,
                  damping ? "s" : "1/s", m.gain_margin_db, m.gain_margin_hz, m.gain_margin_mode + 1,
                  plant.mode_hz[std::max(m.gain_margin_mode, 0)], min_gain_margin_db);
    return fail(why, text);
  }
  if (m.phase_margin_deg < min_phase_margin_deg) {
    const bool damping = options.integral_gain == 0.0;
    std::snprintf(text, sizeof text,
                  "%s %.4g %s leaves a phase margin of %.1f deg at %.2f Hz, below the required %.1f deg: lower it",
                  damping ? "damping_gain" : "integral_gain", damping ? options.damping_gain : options.integral_gain,
                  damping ? "s" : "1/s", m.phase_margin_deg, m.phase_margin_hz, min_phase_margin_deg);
    return fail(why, text);
  }
  return true;
}

}  // namespace hexapose::fusion
