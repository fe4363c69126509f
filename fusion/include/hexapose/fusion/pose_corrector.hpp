#pragma once
/// The controller-facing API: once per control cycle (e.g. 1 kHz) it takes the IMU sample,
/// the six encoder lengths and the commanded pose, and returns the fused platform and TCP
/// pose, the pose error and the strut-length corrections (paper section 5, figures 11-12):
///   1. strapdown-propagate the filter (StrutEkf, strut_ekf.hpp) with the IMU sample; at rest
///      (the command held, the IMU's window still: stationary_* options below) hold the pose
///      instead, and add zero-velocity and zero-rate pseudo-measurements after step 3;
///   2. predict each encoder reading from the machine model (machine_model.hpp): the strut
///      length of the predicted pose, plus the strut flex the bias-corrected IMU implies
///      (lever arm to the CoM, torque term with a band-limited gyro derivative, damping),
///      minus the controller's sag feed-forward at the commanded pose, plus the backlash;
///   3. six scalar updates, one per encoder, each with its own 1-dof chi-square gate; a NaN
///      strut is skipped; the noise is the encoder's own (strut_length_sigma);
///   4. integrity: the encoder-only FK runs beside the filter; the fused pose is published
///      while the windowed NIS of every strut is consistent, otherwise the encoder FK plus a
///      bounded, rate-limited correction (status EncoderFallback), recovering by itself;
///   5. pose error xi with T_fused = T_commanded * Exp(xi) (right perturbation, pose.hpp);
///   6. strut corrections dl = IK(T_commanded * Exp(-xi)) - IK(T_commanded), clamped.
/// step() allocates nothing, throws nothing and logs nothing.
#include <array>
#include <cstdint>
#include <string>

#include "hexapose/fusion/ekf.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/fusion/stationary_detector.hpp"
#include "hexapose/fusion/strut_ekf.hpp"
#include "hexapose/imu/imu_types.hpp"
#include "hexapose/kinematics/forward.hpp"

namespace hexapose::fusion {

/// Legacy form of the flex model (one mass, one stiffness): used as
/// MachineModel::flex.mass_over_stiffness = platform_mass / strut_stiffness when the
/// options' machine model has no flex model of its own.
struct StrutCompliance {
  double platform_mass = 0.0;    ///< moving mass carried by the struts [kg]; 0 disables
  double strut_stiffness = 0.0;  ///< axial stiffness of one strut [N/m]; 0 disables
  bool enabled() const { return platform_mass > 0.0 && strut_stiffness > 0.0; }
};

struct CorrectorOptions {
  EkfOptions ekf;  ///< IMU noise densities, bias walks and initial sigmas (gate_chi2 unused)
  FkOptions fk;
  StrutCompliance compliance;  ///< off by default (legacy; see machine)
  /// The machine model (nominal or from a machine file): flex, sag feed-forward, backlash,
  /// IMU calibration and their priors. Default: no flex, no sag, no backlash. Its
  /// imu.lever_arm all zero means the geometry's; a nonzero imu.accel_bias / gyro_bias is
  /// the bias prior, with its sigma where > 0 (else ekf's initial sigmas).
  MachineModel machine;
  /// 1-dof chi-square gate of each strut's scalar update.
  double strut_gate_chi2 = 25.0;
  /// Estimate the compliance errors c_k as states (true), or carry their prior uncertainty
  /// as noise of the dynamic flex (false, the default: measured better on the shipped
  /// scenario, where the quantisation at rest is not white and the states fit it).
  bool compliance_states = false;
  double compliance_random_walk = 1e-3;  ///< of the relative compliance errors [1/sqrt(s)]
  /// Carry the compliance errors c_k as consider (Schmidt) parameters (StrutEkfOptions::
  /// consider_compliance): in the covariance with their prior, never updated.
  bool compliance_consider = false;
  /// Consider analysis (StrutEkfOptions::consider_analysis): the published covariance
  /// (StrutEkf::analysisCovariance) is that of the error this filter's gains leave, with the
  /// compliance errors' prior and their whole sensitivity, the flex (the static c_k sag_k
  /// included), whichever treatment the filter itself uses, and the CoM's prior through the
  /// flex's sensitivity to it (machine_model.hpp strutFlexCgJacobian); the estimate is
  /// unchanged. Off: the analysis is the filter's own covariance, which held neither
  /// (hexapod-100mm, plants drawn from the priors, 50 seeds: mean pose NEES 17.7 with the MEMS
  /// IMU, 12.1 navigation grade, band 5.1-7.0; on: 5.8 and 5.3; experiments/consistency.hpp).
  /// The inertia and damping priors enter the analysis likewise (strutFlexInertiaJacobian, and
  /// minus the flex rate for the damping time), and the encoders' quantisation as one correlated
  /// error per strut (encoder_resolution). With the 32-entry analysis (CoM only) it cost about
  /// 51 k instructions per step (callgrind, hexapod-100mm, median step: MEMS 68 k -> 119 k,
  /// navigation grade 83 k -> 135 k; median 7.1 -> 10.7 us, p99 17-20 -> 29 us on this machine);
  /// the 48-entry one (inertia, damping, quantisation) took the step with it on from a median
  /// 14.2-14.6 to 20.3-21.4 us (p99 46 -> 57-61 us; latency_benchmark, two runs each, load
  /// 5.5), with it off 8.7-9.1 us either way. So it is off by default: no
  /// output of the corrector, estimate.csv, the C API or the HAL component reads a covariance,
  /// and `estimate`'s 8-h throughput target (50,000 samples/s) fell to 47,500 with it on. Turn
  /// it on to read an honest covariance (ekf().analysisCovariance(), CorrectorOutput::
  /// nis_analysis); experiments::consistencyCorrectorOptions does.
  bool consider_analysis = false;
  /// A process force on the tool the user states (a cut) [N, 1-sigma per axis of b]: the
  /// strut flex it causes is not the inertial flex the machine model predicts from the IMU, so
  /// it enters each reading's noise through strutFlexToolForceJacobian (the mass: the machine
  /// model's sag.mass). 0 (the default): none. Without it a commissioned file's tight sigmas
  /// gate a cut's flex out (hexapod-ringing.yaml: the filter falls back to the encoders).
  double process_force_sigma = 0.0;
  /// The encoders' resolution (one count, the data sheet's) [m]: the consider analysis carries
  /// each reading's quantisation as one error per strut that persists while the strut stands
  /// and decorrelates as it moves (StrutEkfOptions::analysis_quantisation) instead of white
  /// noise; resolution^2 / 12 of the readings' variance (strut_length_sigma) is then taken as
  /// that. Only the analysis reads it. 0 (the default): the quantisation is white noise.
  double encoder_resolution = 0.0;
  /// Carry the backlash offsets as consider parameters (StrutEkfOptions::consider_backlash):
  /// they move only by the play operator (re-seeded to +-h at take-up, shifted with the motor
  /// inside the dead band), never by an update, and h is not learned.
  bool backlash_consider = false;
  /// Correlation time [s] of the IMU model's own errors in the strapdown: the mount
  /// rotation's and the time offset's priors (machine.sigma) times the kinematic acceleration
  /// and its rate, added to the accelerometer noise as a density e sqrt(tau) (pose_corrector.cpp
  /// derives it), and the mount rotation's prior times the rate, added to the gyro's likewise
  /// (a misaligned gyro turns the platform's rotation about the wrong axes: on hexapod-contour's
  /// tilt the navigation-grade gyro otherwise held a 5 mrad misalignment's attitude error against
  /// the encoders, NIS in the thousands). 0 = off (the default): the IMU's own noise only.
  double imu_model_correlation_time = 0.0;
  /// Estimate the residual IMU-to-encoder time offset (beyond imu_delay + the machine
  /// model's time_offset) as a state, with the model's time_offset sigma as its prior, and
  /// publish the pose advanced by it. Off by default: measured on the shipped scenarios (nominal
  /// model, 0.35 ms true lag) it takes the navigation-grade worst error from 48 to 10 um but
  /// costs the MEMS IMU (3.7 -> 5.6 um RMS), whose noise hides the lag it would fit.
  bool time_offset_state = false;
  double backlash_random_walk = 1e-8;  ///< [m/sqrt(s)]
  /// -3 dB frequency of the first-order low-pass on the angular acceleration (torque term) and
  /// on the flex rate (damping term) [Hz].
  double derivative_cutoff_hz = 100.0;
  /// The torque term's angular acceleration from the gyro's derivative instead of the commanded
  /// attitude's. Off by default: the derivative of a MEMS gyro's white noise (about 1 rad/s^2
  /// per sample at 1 kHz) through the platform inertia made the predicted flex noisier than the
  /// encoders, and the more so the better the inertia was known (hexapod-100mm with the true
  /// machine parameters: 9.71 um RMS / 47.7 um max this way, 1.3 / 2.3 um from the commanded).
  /// The commanded attitude is smooth; the servo lag and the ringing it misses are small terms.
  bool angular_acceleration_from_gyro = false;
  /// IMU saturation levels (the sensor file's range) [m/s^2], [rad/s]; 0 = not checked.
  double accel_range = 0.0, gyro_range = 0.0;
  /// Integrity monitor: window of the per-strut NIS average [samples], the average above
  /// which a strut is inconsistent, and consistent cycles before the fused pose returns.
  int nis_window = 200;
  /// Integrity: count the filter as consistent only while its own pose covariance (position
  /// and attitude traces) is below the encoder FK's, J^-1 (diag(strut noise) + P_backlash)
  /// J^-T: a filter that is consistent only because it knows it is lost is not published.
  bool publish_when_more_certain = false;
  double nis_threshold = 6.0;
  int recover_cycles = 100;
  /// Lock-out guard: when every strut fails its gate for `relock_cycles` cycles in a row, or
  /// the monitor has fallen back for `max_fallback_cycles`, the filter's pose is re-seeded
  /// from the encoder FK (covariance inflated) instead of waiting for innovations that its
  /// own gates reject (e.g. after the strapdown integrated a saturated accelerometer burst).
  int relock_cycles = 20;
  int max_fallback_cycles = 1000;
  /// Frozen-encoder guard: a strut whose reading has not changed at all while its commanded
  /// length travelled more than this [m] is skipped (StrutSkipped) until its reading moves.
  /// It must exceed the drive's play plus a few resolution steps; 0 = off.
  double frozen_encoder_travel = 20e-6;
  /// While falling back: the correction to the encoder FK is bounded by these [m], [rad]
  /// and moves by at most correction_rate [m/s, rad/s] per second.
  double fallback_max_position = 10e-6, fallback_max_rotation = 20e-6;
  double fallback_rate = 2e-3;
  /// Samples more than 1.5 periods apart are a gap (integrated with inflated noise); above
  /// max_time_gap [s] the filter is re-seeded from the encoder FK instead.
  double max_time_gap = 0.05;
  /// Group delay of the IMU's own low-pass (band limit) [s]: each sample is advanced by a
  /// first-order lead, x + delay * dx/dt (dx/dt from the previous sample), so the strapdown
  /// and the compliance model see the motion of now, not of `delay` ago. A 2nd-order
  /// Butterworth at f_c delays by sqrt(2) / (2 pi f_c) (fusion::imuGroupDelay). 0 = off.
  double imu_delay = 0.0;
  /// A causal FIR c0 + c1 z^-1 + c2 z^-2 applied, in place of the lead of imu_delay, to the
  /// specific force the strapdown integrates (fusion::imuBandLimitInverse: the band limit's
  /// inverse through second order in frequency, 0.5 % gain error at 40 Hz for 200 Hz at 1 kHz
  /// where the lead leaves 5.8 %); the gyro and the flex prediction keep the lead. Designed for
  /// the fixed rate: after a gap, a non-finite sample, or in the first two after reset: the
  /// lead. The machine's time_offset is still led first-order on top. All zero (default) = off.
  std::array<double, 3> imu_band_limit_inverse = {0.0, 0.0, 0.0};
  /// 1-sigma of each encoder reading against the machine model's prediction [m]: the
  /// encoder's resolution / sqrt(12) when the flex model is on; without one, the unmodelled
  /// flex too (the default).
  double strut_length_sigma = 20e-6;
  /// Corrections larger than this [m] on any strut are scaled down to it (status says so).
  double max_strut_correction = 2e-3;
  /// Stationarity (issue 8, a static dwell): at rest the encoder reading is constant, but a
  /// filter that integrates the IMU noise into velocity and attitude between updates jitters
  /// around it (hexapod-dwell, nominal MEMS: +-0.7 um, 3.99 um max against the encoders'
  /// constant 3.22). A cycle is stationary when the commanded pose has not moved by more than
  /// stationary_command_tolerance [m, rad] per cycle for stationary_settle_time [s] (the
  /// structure's ringing after a move is real motion the IMU sees and the encoders miss: on
  /// the machine-tool plant the 40 Hz mode's envelope falls e-fold in about 0.11 s, to 0.04 um
  /// at 0.5 s) AND the IMU's variance test over the last stationary_window samples passes
  /// (StationaryDetector, stationary_detector.hpp: chi-square at the standard normal deviate
  /// stationary_threshold_z to enter, stationary_exit_z to leave, against the ekf's white-noise
  /// densities at the sample rate), with no IMU fault, saturation or gap in the cycle. reset()
  /// is at rest (its precondition): the settle time counts as passed there, and the first
  /// window tests that stillness instead of waiting to be full. While stationary the filter holds its pose
  /// and velocity (StrutEkf::propagateStationary: residual motion as random walks of
  /// stationary_position_walk [m/sqrt(s)] and stationary_rotation_walk [rad/sqrt(s)]) and
  /// adds the pseudo-measurements of a body at rest (StrutEkf::updateStationary): zero
  /// velocity with stationary_velocity_sigma [m/s] (about the 40 Hz ringing's velocity left
  /// after the settle time), the gyro sample as its bias (ZARU) and the accelerometer sample as
  /// its bias (the attitude left to the encoders), each with its white-noise sigma; the static
  /// flex is predicted from gravity at the filter's attitude, not from the noisy sample, and the
  /// backlash offsets are consider states of the strut updates (a pose offset there). The
  /// encoders' quantisation is then averaged, not followed (measured: the dwell's fused pose
  /// the encoders' FK through the model, 3.2199 / 3.2199 um; hexapod-100mm nominal MEMS
  /// 3.68 / 9.92 -> 3.18 / 9.23 um, the rests before and after its move held).
  /// stationary_updates = false: the strapdown throughout (the behaviour before).
  bool stationary_updates = true;
  double stationary_settle_time = 0.5;         ///< [s]
  double stationary_command_tolerance = 1e-9;  ///< per cycle [m] on p, [rad] on R
  int stationary_window = 100;                 ///< [samples], 2..512
  double stationary_threshold_z = 3.0;         ///< enter [-]
  double stationary_exit_z = 5.0;              ///< leave [-], >= stationary_threshold_z
  double stationary_velocity_sigma = 1e-5;     ///< [m/s]
  double stationary_position_walk = 1e-7;      ///< [m/sqrt(s)]
  double stationary_rotation_walk = 1e-7;      ///< [rad/sqrt(s)]
  /// Keep the filter's prior of every update (StrutEkf::priorState / priorCovariance) for an
  /// offline smoother; off in the controller (a 27x27 copy per cycle).
  bool keep_filter_prior = false;
  bool isValid(std::string* why) const;
};

/// The options for a gyro that holds the attitude for a second better than one encoder cycle
/// measures it: 1-s angle random walk (ekf.gyro_noise_density [rad/s/sqrt(Hz)] times
/// sqrt(1 s)) below strut_length_sigma over the mean platform joint radius of `geometry`,
/// with the flex model on (e.g. the navigation-grade IMU, not the MEMS one). Such a gyro keeps
/// whatever flex-correlated encoder error the updates put into the attitude, so the
/// compliance errors become consider parameters (compliance_consider) and the fallback
/// publishes the encoder FK itself (fallback bounds 0). Such a gyro also holds whatever pose
/// error a backlash offset free to follow the updates would absorb, so the offsets become
/// consider parameters too (backlash_consider), and an accelerometer that quiet is trusted
/// beyond what its uncalibrated mount and time offset allow during a move, so their priors
/// enter the strapdown (imu_model_correlation_time 0.1 s, about one acceleration phase).
/// The MEMS IMU is better with the white-noise treatment (consider: 19.1 against 10.1 um max
/// on hexapod-100mm) and is left as it is. Returns true when it changed `options`.
bool adaptToHoldingGyro(const Geometry& geometry, CorrectorOptions* options);

/// With the flex model on and a resolution > 0 [m] (the machine file's `encoder_resolution`
/// or the drawing's), the encoder noise is its quantisation: strut_length_sigma = resolution /
/// sqrt(12), and the consider analysis carries that quantisation as a standing error
/// (encoder_resolution). Without the flex model, or with no resolution, both are left as they
/// are (the default 20 um covers the unmodelled flex). Returns true when it changed `options`.
bool useEncoderResolution(double resolution, CorrectorOptions* options) noexcept;

/// The options' last derivation step, once the IMU noise and the machine model are set, as
/// `hexapose estimate` and the C API take it: a given `strut_length_sigma` (not 0) is used as
/// it is (isValid refuses a negative or NaN one), 0 means automatic: the encoders'
/// `resolution` sets it (useEncoderResolution; none known: the corrector's default); then the
/// holding-gyro test, which reads that sigma (adaptToHoldingGyro).
void deriveEncoderNoise(const Geometry& geometry, double resolution, double strut_length_sigma,
                        CorrectorOptions* options);

enum class CorrectorStatus {
  Ok,
  ImuOnly,              ///< FK did not converge: the pose is the IMU prediction alone
  MeasurementRejected,  ///< FK pose failed the EKF gate: the pose is the IMU prediction
  CorrectionClamped,    ///< corrections exceeded max_strut_correction and are zeroed
  NonFinite,            ///< NaN/Inf in the inputs or the state; outputs are not valid
  NotInitialised,       ///< step() before reset()
  // Added with the per-strut estimator (issue 8); the values above keep their numbers.
  EncoderFallback,   ///< innovations inconsistent: published pose is the encoder FK + a bounded correction
  StrutSkipped,      ///< one or more struts NaN or outside their gate; the others updated
  ImuFault,          ///< non-finite IMU sample: the previous one held, noise inflated
  TimeGap,           ///< dropped samples: integrated with inflated noise, or re-seeded after a long gap
  BadTimeStep,       ///< time not after the previous sample: state unchanged, last pose repeated
  ImuSaturated,      ///< an IMU axis at its range: accelerometer down-weighted
  SingularJacobian,  ///< the flex could not be predicted (J singular): encoders down-weighted
  CommandNonFinite,  ///< non-finite commanded pose: estimation went on, corrections are zero
};

inline constexpr EnumName<CorrectorStatus> kCorrectorStatusNames[] = {
    {CorrectorStatus::Ok, "ok"},
    {CorrectorStatus::ImuOnly, "imu_only"},
    {CorrectorStatus::MeasurementRejected, "measurement_rejected"},
    {CorrectorStatus::CorrectionClamped, "correction_clamped"},
    {CorrectorStatus::NonFinite, "non_finite"},
    {CorrectorStatus::NotInitialised, "not_initialised"},
    {CorrectorStatus::EncoderFallback, "encoder_fallback"},
    {CorrectorStatus::StrutSkipped, "strut_skipped"},
    {CorrectorStatus::ImuFault, "imu_fault"},
    {CorrectorStatus::TimeGap, "time_gap"},
    {CorrectorStatus::BadTimeStep, "bad_time_step"},
    {CorrectorStatus::ImuSaturated, "imu_saturated"},
    {CorrectorStatus::SingularJacobian, "singular_jacobian"},
    {CorrectorStatus::CommandNonFinite, "command_non_finite"},
};
HEXAPOSE_ENUM_TABLE(CorrectorStatus, kCorrectorStatusNames, CommandNonFinite);
/// Counts per status, indexed by the status (`counts[status]++`).
using CorrectorStatusCounts = EnumArray<CorrectorStatus, int>;
static_assert(kEnumCount<CorrectorStatus> <= 32, "CorrectorOutput::status_flags holds one bit per status");

struct CorrectorOutput {
  double t = 0.0;
  Pose T_b_p_predicted;                            ///< strapdown prediction (the FK seed)
  Pose T_b_p_fk;                                   ///< FK of the measured lengths (compliance-corrected when enabled)
  StrutLengths strut_flex = StrutLengths::Zero();  ///< deflection subtracted from the encoders [m]
  FkSummary fk;                                    ///< its summary
  bool fk_used_fallback = false;
  Pose T_b_p_fused;                                       ///< fused platform pose
  Vec3 p_b_tcp = Vec3::Zero();                            ///< fused TCP position in b [m]
  Vec6 xi_error = Vec6::Zero();                           ///< T_fused = T_commanded * Exp(xi) (rho [m], phi [rad])
  StrutLengths strut_corrections = StrutLengths::Zero();  ///< add to the commanded lengths [m]
  EkfStatus ekf_update = EkfStatus::Ok;
  // Added with the per-strut estimator (issue 8).
  Pose T_b_p_filter;                        ///< the filter's own pose (published when consistent)
  bool fused_published = true;              ///< false: T_b_p_fused is the encoder FK + bounded correction
  int struts_used = 0;                      ///< scalar updates applied this cycle
  StrutLengths nis = StrutLengths::Zero();  ///< this cycle's NIS per strut (NaN: skipped)
  /// The same against the consider analysis's innovation variance (CorrectorOptions::consider_analysis).
  StrutLengths nis_analysis = StrutLengths::Zero();
  StrutLengths nis_window = StrutLengths::Zero();        ///< windowed average NIS per strut
  StrutLengths sag = StrutLengths::Zero();               ///< sag feed-forward at the commanded pose [m]
  StrutLengths backlash = StrutLengths::Zero();          ///< estimated backlash offsets [m]
  StrutLengths compliance_scale = StrutLengths::Ones();  ///< estimated (1 + c_k) [-]
  /// Every status raised this cycle, bit `1u << int(status)`: the returned status is the
  /// most severe cause; this keeps the others (e.g. a NaN command during an encoder fallback).
  unsigned status_flags = 0;
  int filter_reseeds = 0;  ///< times the filter was re-seeded from the encoder FK since reset
  /// This cycle was stationary (CorrectorOptions::stationary_updates): pose held, zero-velocity
  /// and zero-rate pseudo-measurements applied.
  bool stationary = false;
  int64_t stationary_cycles = 0;  ///< stationary cycles since reset
};

class PoseCorrector {
 public:
  /// Keeps a copy of the geometry; g_b comes from its site (imu/gravity.hpp). Throws
  /// std::invalid_argument naming the option when !options.isValid()
  /// ("CorrectorOptions.strut_gate_chi2: must be finite and > 0, got -1").
  PoseCorrector(const Geometry& geometry, const CorrectorOptions& options = {});

  /// Starts at rest: FK of `lengths` from `T_b_p_seed` gives the initial pose (returned
  /// status NonFinite/ImuOnly if that FK fails). `T_b_p_seed` is also taken as the commanded
  /// pose at rest: the reference of the drives' play (pass the commanded pose). `bias` is the
  /// prior IMU bias.
  CorrectorStatus reset(const imu::ImuSample& sample, const StrutLengths& lengths, const Pose& T_b_p_seed,
                        const imu::ImuBias& bias = {});

  /// One control cycle. Allocation-free, noexcept.
  CorrectorStatus step(const imu::ImuSample& sample, const StrutLengths& measured_lengths, const Pose& T_b_p_commanded,
                       CorrectorOutput* out) noexcept;

  const StrutEkf& ekf() const noexcept { return ekf_; }
  /// The geometry the filter runs on: the given one with the machine model's IMU lever arm.
  const Geometry& geometry() const noexcept { return geometry_; }
  const Vec3& gravity() const noexcept { return g_b_; }
  /// The machine model in use (the options' one, with the legacy compliance folded in).
  const MachineModel& machine() const noexcept { return model_; }

 private:
  /// The play operator of strut k for a motor step [m]: true while the strut is inside its dead band.
  bool playBacklash(int k, double motor_step) noexcept;
  Pose platformFromImu(const imu::NavState& x) const noexcept;
  /// The sample with imu_delay's and the time offset's first-order lead.
  imu::ImuSample leadCompensated(const imu::ImuSample& sample) const noexcept;
  /// The accelerometer sample through imu_band_limit_inverse's FIR and the time offset's lead, into
  /// *f_i; false (nothing written) unless the last three samples are one period apart.
  bool bandLimitInverseAccel(const imu::ImuSample& sample, Vec3* f_i) const noexcept;
  imu::ImuSample calibrated(const imu::ImuSample& sample) const noexcept;
  void fillHeld(CorrectorOutput* out) const noexcept;
  bool filterMoreCertain(const Mat66& J, const StrutLengths& variance, const StrutLengths& dynamic_flex) const noexcept;

  Geometry geometry_;  ///< with the machine model's IMU lever arm
  CorrectorOptions options_;
  MachineModel model_;
  Pose T_i_p_;  ///< inverse of the IMU mount
  Vec3 g_b_;
  StrutEkf ekf_;
  Mat3 A_accel_ = Mat3::Identity(), A_gyro_ = Mat3::Identity();  ///< measured -> nominal IMU axes
  double lead_ = 0.0;                                            ///< imu_delay + time_offset [s]

  Pose last_T_b_p_;               ///< last published pose
  Pose last_T_fk_;                ///< last converged encoder FK
  Vec3 v_b_i_fk_ = Vec3::Zero();  ///< IMU velocity from the last two converged encoder FKs [m/s]
  imu::ImuSample last_raw_, last_good_;
  imu::ImuSample last_good2_;        ///< the good sample before last_good_ (imu_band_limit_inverse)
  bool band_limit_inverse_ = false;  ///< imu_band_limit_inverse is not all zero
  double period_ = 0.0;              ///< nominal sample period, from the first step [s]
  Vec3 last_w_p_ = Vec3::Zero(), dw_p_ = Vec3::Zero();
  Vec3 last_a_i_ = Vec3::Zero(), accel_rate_ = Vec3::Zero();  ///< kinematic acceleration in i and its rate
  /// The commanded attitude's last value, rate and (low-passed) angular acceleration in p.
  Mat3 last_R_b_p_cmd_ = Mat3::Identity();
  Vec3 last_w_p_cmd_ = Vec3::Zero(), dw_p_cmd_ = Vec3::Zero();
  int commanded_attitudes_ = 0;  ///< consecutive finite commanded attitudes (0, 1, 2 = rate known)
  StrutLengths last_flex_static_ = StrutLengths::Zero(), flex_rate_ = StrutLengths::Zero();
  StrutLengths last_commanded_ = StrutLengths::Zero(), last_sag_ = StrutLengths::Zero();
  /// Backlash as a play operator (the drive's dead band): the reading follows the motor only
  /// with its play taken up on one side. side_ +1 / -1: taken up, offset +h / -h; 0: inside
  /// the dead band (at rest after reset, or crossing it after a reversal).
  Eigen::Matrix<int, 6, 1> side_ = Eigen::Matrix<int, 6, 1>::Zero();
  Eigen::Matrix<bool, 6, 1> taken_up_ = Eigen::Matrix<bool, 6, 1>::Constant(false);  ///< once since reset
  StrutLengths half_play_ = StrutLengths::Zero();        ///< h: learned while taken up, else the nominal [m]
  StrutLengths half_play_sigma_ = StrutLengths::Zero();  ///< its 1-sigma [m]
  StrutLengths last_motor_ = StrutLengths::Zero();       ///< commanded motor-side length l_c + sag [m]
  StrutLengths nis_window_ = StrutLengths::Zero();
  StrutLengths compliance_sigma_ = StrutLengths::Zero();  ///< relative prior 1-sigma of c_k
  Vec6 published_correction_ = Vec6::Zero();
  bool fallback_ = false;
  bool recovering_ = false;  ///< returning from a fallback at the rate limit
  int consistent_streak_ = 0;
  StrutLengths last_reading_ = StrutLengths::Zero();  ///< last encoder reading that changed
  StrutLengths travel_ = StrutLengths::Zero();        ///< commanded travel since it changed [m]
  int rejected_streak_ = 0;                           ///< cycles in a row with every strut outside its gate
  int fallback_cycles_ = 0;                           ///< cycles in a row in the encoder fallback
  int filter_reseeds_ = 0;
  StationaryDetector detector_;
  Pose last_T_cmd_;             ///< last finite commanded pose (stationarity)
  bool have_last_cmd_ = false;  ///< last_T_cmd_ is set
  double command_still_ = 0.0;  ///< time the commanded pose has been held [s]
  int64_t stationary_cycles_ = 0;
  bool have_commanded_ = false;
  bool initialised_ = false;
};

}  // namespace hexapose::fusion
