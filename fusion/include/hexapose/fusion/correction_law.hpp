#pragma once
/// The closed-loop correction law (issue 10): what the controller adds to the commanded strut
/// lengths each servo cycle, from the commanded trajectory, the shared machine model and the
/// fused pose error of PoseCorrector. Three terms, summed, then clamped and rate-limited:
///
/// 1. Inertial feed-forward of the strut flex. The encoders and the servo sit on the motor
///    side of each strut, l_m = l + flex (machine_model.hpp), and the servo drives l_m to the
///    commanded l_c + d (d the controller's gravity-sag feed-forward). For the true strut to
///    be at l_c the motor side must be at l_c + flex(commanded motion), so
///      u_ff = flex(T_c, a_c, w_c, dw_c) - d(T_c),
///    flex from strutFlex() with the specific force of the *commanded* motion
///    f_cg = R_c^T (a_c - g_b) (static_sag_correction: where an identified compliance and
///    the controller's sag configuration disagree the static part is corrected too), or with
///    the inertial part f_cg = R_c^T a_c alone and d = 0 (default: the sag the controller is
///    configured with is trusted, the same form as the plant's sag feed-forward), minus
///    the strut damping lag tau_c d(flex)/dt (the spring-damper x + tau_c x' = F / k).
///    a_c, w_c, dw_c come from the commanded platform poses by backward finite differences
///    (three samples: the acceleration is that of one sample ago). The term then reaches the
///    strut through the hook's one-sample delay and the servo's first-order lag 1 / w_s, so
///    it is advanced by a first-order lead u_ff + t_lead du_ff/dt with
///      t_lead = 1 / w_s + 2.5 T      (servo, hook delay, difference lag: 1 + 1 + 0.5 T).
///    The feed-forward is open loop: it cannot destabilise, it only needs the model.
///
///    The static part (static_sag_correction), made robust to a compliance scale error. Its
///    strut-space correction is D = F - S, F = flex(R_c^T (-g_b)) the model's gravity flex and
///    S the controller's sag feed-forward. F ~ 8 um per strut on the machine-tool hexapod, the
///    machine's true mismatch F_true - S ~ 1-2 um: a model whose compliance is off by a factor
///    f (F = f F_true) predicts D = (f - 1) F_true + (F_true - S), and for |f - 1| = 0.3 the
///    first term outweighs the second, so applying D makes the machine worse than no
///    correction. Split F in the metric in which the TCP error is measured (the TCP position:
///    <a, b> = (A a).(A b), A a = rho + phi x p_p_tcp with (rho, phi) = J^-1 a) into the part
///    along the controller's own sag and the rest:  F = beta S + F_perp,  beta = <F, S> / <S, S>.
///    Suppose the true compliance is the model's divided by some f in [1 - t, 1 + t] (t =
///    compliance_tolerance). Then the true static error is
///      d(f) = (beta / f - 1) S + F_perp / f,
///    and the correction u = F_perp + c S leaves d(f) - u. The F_perp part: <S, F_perp> = 0, so
///    |d - u|^2 = |d|^2 - 2 <d, u> + |u|^2 with <d, F_perp> = |F_perp|^2 / f, a decrease by
///    |F_perp|^2 (2 / f - 1) > 0 for every f < 2: always applied in full. The part along S:
///    the true coefficient beta / f - 1 lies in [beta / (1 + t) - 1, beta / (1 - t) - 1], and a
///    c makes no f worse only if c lies between 0 and twice every value of that interval: when
///    the interval holds 0 (|beta - 1| below about t: the model cannot tell whether the sag
///    feed-forward is too small or too large) the only such c is 0; otherwise c is the
///    interval's end nearest 0 (right for the extreme f, better than nothing for every other
///    one). t = 0 gives c = beta - 1, u = D (the whole correction, trusted). This is the
///    minimax version of shrinking a correction by its uncertainty (the MMSE gain
///    D^2 / (D^2 + sigma^2) with sigma = t |beta| |S| along S, ~t |F_perp| across it).
///    Without a sag feed-forward (S = 0) u = F. The guarantee is for the static TCP position
///    error at each pose; rotation and contour error are checked by closed_loop_benchmark.
/// 2. Integral action on the fused pose error xi (T_fused = T_c Exp(xi), right perturbation):
///    the strut-length error e = J(T_c) xi, and u_I[k+1] = u_I[k] - K_i T e[k], clamped to
///    +-max_correction (anti-windup), e reduced by a dead band first. K_i [1/s] sets the time constant 1 / K_i with
///    which a constant error the estimator sees (a sag or feed-forward model error) is removed. It is held (not
///    updated) in a cycle whose estimate is not valid.
/// 3. Optional active damping of the structural mode: u_D = -K_d HP(e'), e' the strut-rate
///    error J (xi_dot) from the IMU-driven estimate, HP a first-order high-pass at
///    damping_highpass_hz (removes the velocity drift), K_d [s].
///
/// Stability (loopMargins): per structural mode, the loop from u to the strut error is
///   L(z) = C(z) z^-1 ZOH S(s) P_i(s),  C = K_i T / (z - 1) + K_d HP(z) (z - 1) / (T z)
///   S = w_s / (s + w_s) the servo, P_i = (2 zeta_i w_i s + w_i^2) / (s^2 + 2 zeta_i w_i s + w_i^2)
/// the strut spring-damper carrying mode i (motor side -> platform), the estimator taken as
/// exact (E = 1, or a first-order low-pass at estimator_bandwidth_hz). Evaluated at
/// s = j w, z = e^{j w T} on a log grid up to Nyquist, over all six modes; the gain and phase
/// margins are the smallest found (phase margin: 180 + arg L at the first gain crossover; at a
/// later one, where a resonance lifts |L| above 1 again, the angle between L and -1). A law whose margins fall below
/// the required ones is refused (checkLoop) with a message naming the gain that limits it.
///
/// CorrectionLaw::step() allocates nothing, throws nothing and logs nothing.
#include <string>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::fusion {

struct CorrectionLawOptions {
  double sample_period = 1e-3;  ///< servo cycle T [s]
  bool feed_forward = true;     ///< inertial flex feed-forward (term 1)
  /// Include gravity in the feed-forward's specific force and subtract the controller's sag
  /// feed-forward (corrects a mis-configured sag with an identified compliance). Off: the
  /// inertial part only, f_cg = R_c^T a_c, and the configured sag is trusted (right for the
  /// nominal model, whose compliance error would otherwise become a static offset).
  bool static_sag_correction = false;
  /// The relative error t of the model's compliance (mass_over_stiffness, all struts by one
  /// factor) that the static sag correction must not turn against the machine [-], < 1: the
  /// part of the correction along the controller's own sag feed-forward is applied only
  /// beyond it (derivation above). 0 = the model trusted as it is; 0.3 = issue 10's
  /// robustness requirement (costs a commissioned file most of its static correction).
  /// Negative (default): three times the model's own 1-sigma of that common factor,
  /// sigma_s = 1 / sqrt(sum_k (value_k / sigma_k)^2) over the struts (MachineModelSigma):
  /// ~0.6 % for a commissioned file, 37 % for the drawing's 30 % priors; capped at 0.9.
  double compliance_tolerance = -1.0;
  double servo_bandwidth_hz = 30.0;  ///< the controller's own servo bandwidth, for the lead [Hz]
  double integral_gain = 0.5;        ///< K_i [1/s]; 0 = off; time constant 1 / K_i
  /// Dead band of the integral [m]: each strut integrates sign(e) max(|e| - band, 0), so an
  /// error the estimator cannot resolve (the encoders' backlash, b / 2) is not chased.
  double integral_deadband = 10e-6;
  double damping_gain = 0.0;          ///< K_d [s]; 0 = off
  double damping_highpass_hz = 2.0;   ///< high-pass of the strut-rate error [Hz]
  double max_correction = 1e-3;       ///< clamp of each strut's total correction [m]
  double max_correction_rate = 0.05;  ///< rate limit of each strut's correction [m/s]
  bool isValid(std::string* why) const;
};

enum class CorrectionStatus {
  Ok,
  Limited,         ///< the clamp or the rate limit cut the correction
  IntegratorHeld,  ///< the estimate was not valid: integral and damping held, feed-forward on
  Singular,        ///< the commanded pose's Jacobian is singular: feed-forward zero this cycle
  NonFinite,       ///< NaN/Inf input: the previous correction is repeated
  NotInitialised,  ///< step() before reset()
};

/// The names before issue 13 were kebab-case (`integrator-held`): still parsed, never written.
inline constexpr EnumName<CorrectionStatus> kCorrectionStatusNames[] = {
    {CorrectionStatus::Ok, "ok"},
    {CorrectionStatus::Limited, "limited"},
    {CorrectionStatus::IntegratorHeld, "integrator_held", "integrator-held"},
    {CorrectionStatus::Singular, "singular"},
    {CorrectionStatus::NonFinite, "non_finite", "non-finite"},
    {CorrectionStatus::NotInitialised, "not_initialised", "not-initialised"},
};
HEXAPOSE_ENUM_TABLE(CorrectionStatus, kCorrectionStatusNames, NotInitialised);
using ::hexapose::toString;

/// One cycle's inputs. The pose error and its rate come from the estimator, the commanded
/// pose from the controller's interpolator; never the plant's truth.
struct CorrectionInput {
  Pose T_b_p_commanded;          ///< commanded platform pose of this cycle
  bool estimate_valid = true;    ///< the estimator's status allows using xi_error
  Vec6 xi_error = Vec6::Zero();  ///< T_fused = T_commanded * Exp(xi) (rho [m], phi [rad])
  /// Rate of the pose error (rho' [m/s], phi' [rad/s]), for the damping term only.
  Vec6 xi_error_rate = Vec6::Zero();
};

struct CorrectionOutput {
  StrutLengths correction = StrutLengths::Zero();    ///< add to the commanded lengths [m]
  StrutLengths feed_forward = StrutLengths::Zero();  ///< term 1 (with lead) [m]
  /// The static sag part of term 1 (u = F_perp + c S above; 0 without static_sag_correction) [m]
  StrutLengths static_sag = StrutLengths::Zero();
  double sag_ratio = 0.0;  ///< beta = <F, S> / <S, S> of this cycle (0 without a sag feed-forward) [-]
  StrutLengths integral = StrutLengths::Zero();     ///< term 2 [m]
  StrutLengths damping = StrutLengths::Zero();      ///< term 3 [m]
  StrutLengths strut_error = StrutLengths::Zero();  ///< e = J xi [m]
};

/// The robust static sag correction of the header, u = F_perp + c S: F the model's weight
/// flex, S the controller's sag feed-forward (strut space [m]), split in the TCP position
/// metric at the pose whose Jacobian is J (p_p_tcp the TCP in p); t the compliance tolerance.
struct StaticSagSplit {
  StrutLengths correction = StrutLengths::Zero();  ///< u [m]
  double sag_ratio = 0.0;                          ///< beta = <F, S> / <S, S> (0 without S) [-]
  double sag_coefficient = 0.0;                    ///< c, the part of S applied [-]
};
/// False when J is singular or u is not finite.
bool robustStaticSag(const Mat66& J, const Vec3& p_p_tcp, const StrutLengths& F, const StrutLengths& S, double t,
                     StaticSagSplit* out) noexcept;

class CorrectionLaw {
 public:
  /// `model` is what the controller knows (the nominal model or a machine file), `g_b` the
  /// gravity the controller uses [m/s^2]. Throws std::invalid_argument naming the option when
  /// !options.isValid() or !model.isValid() ("CorrectionLawOptions.integral_gain: must be ...").
  CorrectionLaw(const Geometry& geometry, const MachineModel& model, const Vec3& g_b,
                const CorrectionLawOptions& options = {});

  /// Starts at rest at the commanded pose: all terms zero, difference history filled with it.
  void reset(const Pose& T_b_p_commanded);

  /// One servo cycle. Allocation-free, noexcept.
  CorrectionStatus step(const CorrectionInput& in, CorrectionOutput* out) noexcept;

  const CorrectionLawOptions& options() const noexcept { return options_; }
  /// The compliance tolerance t in use (the option, or the one derived from the model's sigma).
  double complianceTolerance() const noexcept { return tolerance_; }

 private:
  Geometry geometry_;
  MachineModel model_;
  Vec3 g_b_;
  CorrectionLawOptions options_;
  double tolerance_ = 0.0;
  Pose history_[3];  ///< commanded poses k-2, k-1, k
  StrutLengths last_ff_raw_ = StrutLengths::Zero();
  StrutLengths last_flex_ = StrutLengths::Zero();
  StrutLengths integral_ = StrutLengths::Zero();
  StrutLengths last_rate_error_ = StrutLengths::Zero();
  StrutLengths highpassed_rate_ = StrutLengths::Zero();
  StrutLengths last_correction_ = StrutLengths::Zero();
  int cycles_ = 0;
  bool initialised_ = false;
};

/// The linearised plant each strut's loop sees, from the nominal machine (what the
/// controller is configured with).
struct LoopPlant {
  double sample_period = 1e-3;                ///< [s]
  double servo_bandwidth_hz = 30.0;           ///< [Hz]
  Vec6 mode_hz = Vec6::Constant(40.0);        ///< structural modes [Hz]
  Vec6 damping_ratio = Vec6::Constant(0.03);  ///< their damping ratios [-]
  double estimator_bandwidth_hz = 0.0;        ///< first-order estimator lag [Hz]; 0 = exact
};

struct LoopMargins {
  double gain_margin_db = 0.0;            ///< smallest over modes (+Inf where the phase never reaches -180)
  double phase_margin_deg = 0.0;          ///< smallest over modes (+Inf where |L| never reaches 1)
  double gain_margin_hz = 0.0;            ///< frequency of the limiting phase crossover [Hz]
  double phase_margin_hz = 0.0;           ///< frequency of the limiting gain crossover [Hz]
  int gain_margin_mode = -1;              ///< 0-based mode index of the limiting phase crossover
  bool gain_margin_from_damping = false;  ///< at that frequency |K_d term| > |K_i term|
};

/// Gain and phase margins of the law's feedback terms around the plant (the derivation is
/// above). The feed-forward does not enter. No feedback gain: both margins +Inf.
LoopMargins loopMargins(const LoopPlant& plant, const CorrectionLawOptions& options);

/// True when the margins are at least min_gain_margin_db and min_phase_margin_deg; else false
/// and `why` names the offending gain, its value, the margin and the frequency.
bool checkLoop(const LoopPlant& plant, const CorrectionLawOptions& options, double min_gain_margin_db,
               double min_phase_margin_deg, LoopMargins* margins, std::string* why);

}  // namespace hexapose::fusion
