#pragma once
/// Commissioning (issue 9): identify the machine model (fusion/machine_model.hpp) from one
/// recorded excitation move, as one batch least-squares problem over the whole record.
///
/// Trajectory. The true platform pose is the commanded one (FK of the commanded lengths,
/// smooth, its velocity and acceleration by central differences) times a small deviation
///   T_b_p(t) = T_c(t) * Exp(delta(t)),  delta = (rho, phi) a uniform cubic B-spline in R^6
/// with knots every `knot_spacing` (servo lag, flex ringing: tens of um, tens of urad).
/// To first order in delta (|delta|^2 / strut length < 10 nm):
///   l(T) = l_c + J_c delta,
///   f_p  = (I - [phi]x) (R_c^T (a_c - g_b) + rho'' + 2 w_c x rho' + dw_c x rho + w_c x (w_c x rho)),
///   w_p  = (I - [phi]x) w_c + phi',   dw_p = (I - [phi]x) dw_c - phi' x w_c + phi''.
/// Encoder residual of strut k at sample t (machine_model.hpp; J_c, sag at the commanded pose):
///   z_k + sag_k - l_c,k - [J_c delta]_k - flex_k + tau_k d/dt(flex_k) - (b_k / 2) s_k(t),
///   flex_k = (m/k)_k [ J_c^-T (f_cg, p_cg x f_cg + G dw + w x G w) ]_k   (strut spring-damper:
///   the spring shortens by F/k low-passed with tau = c/k, so to first order F/k - tau d(F/k)/dt;
///   d/dt of the load from the measured IMU, a second-order term), s_k the side of the play:
///   the backlash hysteresis run on the commanded motor-side length l_c + sag (+1 pushing
///   out, -1 pulling in, 0 before the first move).
/// IMU residual at sample t (the motion at t - time_offset through the sensor file's band
/// limit, known: its impulse response, BandLimitModel::Filtered, or its DC group delay,
/// GroupDelay):
///   f_meas - (I + S_a) Exp(theta)^T R_p_i^T (f_p + dw x r + w x (w x r)) - b_a,
///   w_meas - (I + S_g) Exp(theta)^T R_p_i^T w_p - b_g,   r the lever arm.
/// Each residual is divided by its 1-sigma (encoder resolution / sqrt(12), IMU white noise
/// over its bandwidth); Huber loss; every parameter has a Gaussian prior (the nominal model's
/// sigma). The covariance of the parameters comes from the banded information (the spline and
/// the initial play marginalised, commission/src/banded_covariance.hpp); a parameter whose
/// posterior sigma is not below `unobservable_ratio` times its prior sigma is flagged
/// unobservable and reported at its prior (value and sigma), not as a fit.
/// Gauge: each sensor sees only S - [theta]x (to first order), so a common rotation of both
/// sensors' axes is indistinguishable from the mount rotation. The fit keeps S_a symmetric
/// (the accelerometer's axes are non-orthogonal, not rotated) and gives every rotation to
/// theta; S_g is free. commission::toIdentifiedGauge maps any (S_a, S_g, theta) there.
#include <optional>
#include <string>
#include <vector>

#include "hexapose/core/enum_table.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/imu/imu_types.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::commission {

/// Where each series of a record came from (file names), for checkRecord's messages; an
/// empty name leaves the message unprefixed.
struct RecordSources {
  std::string imu, encoders, commanded, geometry;
};

/// One recorded excitation: every vector has one entry per sample, on one clock t [s],
/// uniformly sampled. Encoders are what the controller reports (sag already subtracted).
struct CommissioningRecord {
  RecordSources sources;
  Geometry geometry;
  Vec3 g_b = Vec3::Zero();              ///< gravity in b [m/s^2]
  std::vector<double> t;                ///< [s]
  std::vector<StrutLengths> encoders;   ///< z [m]
  std::vector<StrutLengths> commanded;  ///< l_c [m]
  std::vector<imu::ImuSample> imu;      ///< measured, stamped on the same clock
};

/// Checks a record: same lengths and the same clock in every series, uniform sampling, at
/// least 1 s, finite values, commanded lengths inside the stroke, the encoders within
/// `max_encoder_gap` of the commanded lengths (a record of another machine does not match
/// its geometry). On failure returns false and names the file (record.sources), the series,
/// the sample and the strut.
bool checkRecord(const CommissioningRecord& record, double max_encoder_gap, std::string* why);

/// A record from recorded series on the IMU's clock (t = the IMU's stamps), with gravity in b
/// from the geometry's site; checkRecord still has to accept it.
CommissioningRecord recordFromSeries(const Geometry& geometry, std::vector<imu::ImuSample> imu,
                                     std::vector<StrutLengths> encoders, std::vector<StrutLengths> commanded,
                                     const RecordSources& sources);

/// The deviation spline delta(t) = sum_m B_m(u) c_{j+m}, u = (t - t0) / h - j.
struct DeviationSpline {
  double t0 = 0.0;
  double h = 0.002;
  std::vector<Vec6> control;  ///< (rho [m], phi [rad])
  /// The knots for a record spanning [t_first, t_last], all control points 0.
  static DeviationSpline covering(double t_first, double t_last, double h);
  Vec6 value(double t) const;
};

/// How the IMU residuals take the sensor's band limit (its impulse response imu_filter and its
/// DC group delay filter_delay, both from the sensor file; without imu_filter both models are
/// GroupDelay). In both, time_offset is the IMU's clock lag alone, the band limit's delay
/// excluded: the sample stamped t is the band limit's output for the motion sampled at
/// t - time_offset, t - time_offset - dt, ... (fusion::MachineModel, docs/formats.md).
enum class BandLimitModel {
  /// The whole motion at t - time_offset - filter_delay. The band limit's group delay grows
  /// with frequency (2nd-order 200 Hz Butterworth at 1 kHz: 973 us at DC, 1018 us at 40 Hz,
  /// 1149 us at 80 Hz): on the 60 s MEMS commissioning the time offset came out +29 to +35 us
  /// late with a 2.5 us sigma. (Taking only the commanded motion through the filter, the
  /// deviation at the DC delay, left +26.5 us on seed 4001: the deviation's phase sets it.)
  GroupDelay,
  /// The whole prediction through imu_filter (FilteredImuResidual: the commanded motion
  /// filtered on its sample grid, the deviation through its filtered spline basis over the
  /// impulse response's span, the default): time offset -5.6 us on seed 4001; 64.9 s wall
  /// against GroupDelay's 51.2 s there (side by side, load 4).
  Filtered,
};
inline constexpr EnumName<BandLimitModel> kBandLimitModelNames[] = {
    {BandLimitModel::GroupDelay, "group_delay"},
    {BandLimitModel::Filtered, "filtered"},
};
HEXAPOSE_ENUM_TABLE(BandLimitModel, kBandLimitModelNames, Filtered);

/// Which solver minimises the identification's least-squares problem (both Levenberg-Marquardt
/// with the same tolerances and trust region, the same estimates to well within their sigmas).
enum class IdentifySolver {
  /// The block-banded normal equations of the deviation spline's chain with the machine
  /// parameters as a dense border, factored by a banded Cholesky and the border's Schur
  /// complement (commission/src/banded_solver.hpp).
  Banded,
  /// Ceres' trust region with SPARSE_NORMAL_CHOLESKY (SuiteSparse), for A/B comparisons.
  Ceres,
};
inline constexpr EnumName<IdentifySolver> kIdentifySolverNames[] = {
    {IdentifySolver::Banded, "banded"},
    {IdentifySolver::Ceres, "ceres"},
};
HEXAPOSE_ENUM_TABLE(IdentifySolver, kIdentifySolverNames, Ceres);

/// Along what the encoders' quantisation error decorrelates in the sigmas
/// (IdentifyOptions::encoder_resolution): rho = exp(-d / resolution) with d
enum class QuantisationCorrelation {
  /// none: every encoder residual independent, the sigmas (J^T J)^-1 as before the sandwich;
  /// on seeds 1-20 of commissioning.yaml 42 of the 53 observable parameters within 3 sigma in
  /// >= 95 % of the runs, against 47 with Position (docs/commissioning.md): the default until
  /// that sweep, and what any option gives without a known encoder resolution
  White,
  /// the length the strut's encoder side travelled between successive samples (a Gauss-Markov
  /// error along the record, as the estimator's consider analysis): one error for a whole
  /// rest, independent errors for two rests apart in time even at one position
  Travel,
  /// the default: the distance between the two samples' encoder-side positions, whenever they were taken:
  /// every visit of one position reads one count, so rests at one pose share one error
  /// (the quantisation error is a function of the position; the exponential stands for its
  /// sawtooth's correlation over the fraction of a count)
  Position,
};
inline constexpr EnumName<QuantisationCorrelation> kQuantisationCorrelationNames[] = {
    {QuantisationCorrelation::White, "white"},
    {QuantisationCorrelation::Travel, "travel"},
    {QuantisationCorrelation::Position, "position"},
};
HEXAPOSE_ENUM_TABLE(QuantisationCorrelation, kQuantisationCorrelationNames, Position);

/// The largest gyro sigma per sample over the knot spacing [rad/s^2] at which
/// commission::optionsFor lets the flex load take the deviation's phi''
/// (IdentifyOptions::load_angular_acceleration): the navigation-grade gyro (1.8e-5 rad/s at 1
/// kHz) gives 0.009, the MEMS one (1.4e-3 rad/s) 0.7.
inline constexpr double kLoadPhiDdMaxNoise = 0.1;

struct IdentifyOptions {
  double knot_spacing = 0.002;                       ///< [s] of the deviation spline
  int imu_decimation = 2;                            ///< use every n-th IMU sample (its noise is band-limited)
  double encoder_sigma = 1e-6 / 3.4641016151377544;  ///< [m]: resolution / sqrt(12)
  /// The encoders' resolution, one count [m] (the prior's data-sheet encoder_resolution), 0 when
  /// unknown. With > 0 and a quantisation_correlation other than White the sigmas are the sandwich of the fit with the
  /// quantisation's correlation (the estimate is the same): each strut's quantisation error, variance resolution^2 /
  /// 12, stands while its encoder side stands and decorrelates as it travels, rho = exp(-|travel| / resolution) between
  /// successive samples (a Gauss-Markov error in travelled length, as the estimator's consider analysis, fusion
  /// StrutEkf); the rest of encoder_sigma^2 white. The fit weighs every sample as an independent reading, so a rest of
  /// N samples counted as N readings of one error: the white sigmas of what the rests inform (the backlash) were too
  /// small (commission/src/banded_covariance.hpp). 0: the white sigmas, (J^T J)^-1, with IdentifyResult::sigma_note
  /// saying so.
  double encoder_resolution = 0.0;
  QuantisationCorrelation quantisation_correlation = QuantisationCorrelation::Position;
  Vec3 accel_sigma = Vec3::Constant(1e-2);  ///< per sample [m/s^2]
  Vec3 gyro_sigma = Vec3::Constant(1e-4);   ///< per sample [rad/s]
  double filter_delay = 0.0;                ///< the IMU's known band-limit group delay [s]
  /// The IMU's band limit as its impulse response per sample (h_0..h_M, sum 1), for
  /// band_limit (empty: GroupDelay whatever band_limit says).
  std::vector<double> imu_filter;
  BandLimitModel band_limit = BandLimitModel::Filtered;
  double huber = 4.0;  ///< Huber threshold in sigmas
  int max_iterations = 20;
  /// Relative cost change that ends a pass (the cost is ~0.5 per residual at the optimum; on
  /// the short record 1e-6 instead of 1e-10 takes 25 instead of 38 iterations and moves no
  /// estimate by more than 0.03 sigma).
  double function_tolerance = 1e-6;
  int backlash_passes = 2;  ///< recompute the play's sides with the new backlash
  /// Whether the encoder residual's flex load takes the deviation's angular acceleration phi''
  /// (residuals.hpp EncoderResidual). Left out, the load misses the flex of the platform's
  /// rotational ringing (20-50 nm RMS per strut on the machine-tool plant), and that omission
  /// is what biased the compliance (-0.4 to -1.0 %), the inertia over mass and the CoM (z -3.2
  /// mm) on error-free data. Taken in with a noisy gyro, phi'' is its white noise
  /// differentiated twice (about 1 rad/s^2 per sample with the MEMS gyro) and, as a regressor,
  /// dilutes the inertia and the CoM towards zero: commission::optionsFor takes it in only
  /// when the gyro's per-sample sigma over the knot spacing is below kLoadPhiDdMaxNoise.
  bool load_angular_acceleration = false;
  /// Weigh the N samples where a strut reads the same count at the same commanded length (a
  /// rest, or rests at one pose) as one reading (1 / sqrt(N) on each): their quantisation
  /// error is one (identify.cpp encoderRunWeights).
  /// Off by default: on the 60 s commissioning it halves the exact-data backlash errors, but
  /// on MEMS seeds 4001 and 7 it moved the CoM z from +3.6 / +7.3 mm to -14.2 / -9.9 mm (the
  /// compliance from +6.0 / +4.6 % to +4.3 / +1.8 % on strut 1): not yet measured over seeds.
  bool weigh_encoder_runs = false;
  int threads = 2;
  IdentifySolver solver = IdentifySolver::Banded;
  double unobservable_ratio = 0.5;  ///< posterior / prior sigma above which a parameter is unobservable
  bool covariance = true;
  bool progress = false;  ///< print the solver's iterations to stdout
  bool isValid(std::string* why) const;
};

enum class IdentifyStatus {
  Converged,         ///< the solver converged and the covariance is available
  NoConvergence,     ///< the iteration limit was reached (the result is the last iterate)
  CovarianceFailed,  ///< converged, but the information matrix is rank deficient
  SolverFailed,      ///< the solver failed (the message says why)
};
/// The names before issue 13 were kebab-case (`no-convergence`): still parsed, never written.
inline constexpr EnumName<IdentifyStatus> kIdentifyStatusNames[] = {
    {IdentifyStatus::Converged, "converged"},
    {IdentifyStatus::NoConvergence, "no_convergence", "no-convergence"},
    {IdentifyStatus::CovarianceFailed, "covariance_failed", "covariance-failed"},
    {IdentifyStatus::SolverFailed, "solver_failed", "solver-failed"},
};
HEXAPOSE_ENUM_TABLE(IdentifyStatus, kIdentifyStatusNames, SolverFailed);
using ::hexapose::toString;

/// One scalar parameter, named as the issue names them (`backlash[3]`, SI units).
struct ParameterReport {
  std::string name;
  std::string unit;
  double nominal = 0.0;  ///< prior value
  double prior_sigma = 0.0;
  double estimate = 0.0;  ///< the prior value when unobservable
  double sigma = 0.0;     ///< the prior sigma when unobservable
  double fitted = 0.0;    ///< what the solver returned (also for unobservable ones)
  double fitted_sigma = 0.0;
  /// the fit's sigma with every residual white, (J^T J)^-1 (= fitted_sigma without a known
  /// encoder resolution); `observable` is decided on it (the information, not the noise model)
  double white_sigma = 0.0;
  bool observable = true;
  /// A parametric-bootstrap correction's figures (commission/bootstrap.hpp; none without one):
  /// estimate and sigma above are then the corrected ones.
  struct Bootstrap {
    double fit_estimate = 0.0;  ///< the fit's estimate before the correction
    double fit_sigma = 0.0;     ///< the fit's sigma
    double bias = 0.0;          ///< mean over the replicas of (replica estimate - replica truth)
    double spread = 0.0;        ///< the replicas' sample standard deviation of that error
    bool corrected = false;     ///< estimate = fit_estimate - bias (the observable parameters)
  };
  std::optional<Bootstrap> bootstrap;
};

struct IdentifyResult {
  IdentifyStatus status = IdentifyStatus::SolverFailed;
  fusion::MachineModel model;  ///< identified values and 1-sigmas (unobservable ones at the prior)
  std::vector<ParameterReport> parameters;
  DeviationSpline deviation;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double encoder_rms = 0.0;  ///< [m] final encoder residual RMS
  Vec3 accel_rms = Vec3::Zero(), gyro_rms = Vec3::Zero();
  double solve_seconds = 0.0, covariance_seconds = 0.0;
  size_t samples = 0;  ///< of the record (all chunks)
  int chunks = 1;      ///< identifyInChunks: how many were combined
  /// identifyInChunks with chunk_every > 1 (a documented decimation): the chunks read and
  /// checked but not solved, their samples, and the start time [s] of every chunk solved.
  int chunks_skipped = 0;
  size_t samples_skipped = 0;
  std::vector<double> chunk_starts;
  std::string message;
  /// What the sigmas are: with the quantisation's correlation (IdentifyOptions::encoder_resolution)
  /// or, without a known resolution, the white ones (a note saying so); empty without a covariance.
  std::string sigma_note;
  bool sigma_with_quantisation = false;
  std::string solver_report;  ///< the solver's report of the last pass
  bool usable() const { return status == IdentifyStatus::Converged || status == IdentifyStatus::CovarianceFailed; }
};

/// What one identification needs: the record, the prior and the options; for a simulated
/// run also the truth, to score the fit (never given to it).
struct CommissioningSetup {
  std::string description;  ///< where the record comes from, for the reports
  double rate_hz = 0.0;     ///< of the record
  CommissioningRecord record;
  fusion::MachineModel prior;
  IdentifyOptions options;
  std::optional<fusion::MachineModel> truth;
};

/// Identifies the machine from `record`, starting from and regularised by `prior` (its
/// values and sigmas; a sigma of 0 holds that parameter fixed). Precondition:
/// checkRecord(record) and options.isValid().
IdentifyResult identifyMachine(const CommissioningRecord& record, const fusion::MachineModel& prior,
                               const IdentifyOptions& options);

/// The same IMU errors in the gauge the fit uses (S_a symmetric): theta' with
/// S_a - [theta]x = S_a' - [theta']x, S_a' = sym(S_a - [theta]x), S_g' = S_g - [theta]x + [theta']x
/// (first order in S and theta, as the model).
fusion::ImuCalibration toIdentifiedGauge(const fusion::ImuCalibration& calibration);

/// The flat parameter list of a model (values, sigmas; names as in ParameterReport).
std::vector<ParameterReport> flattenModel(const fusion::MachineModel& model);

/// Sets the value and sigma of entry `index` of flattenModel's list in `model`.
/// Precondition: index < flattenModel(*model).size().
void setFlatParameter(fusion::MachineModel* model, size_t index, double value, double sigma);

/// How the tables show a parameter (name and SI unit as in ParameterReport): the factor from
/// SI and the unit shown (um, us^2, us, mm, mrad, ug, deg/h, ppm; otherwise SI).
struct DisplayUnit {
  double scale = 1.0;
  std::string unit;
};
DisplayUnit displayUnit(const std::string& name, const std::string& unit);

/// docs/formats.md section 17: a JSON list, one object per scalar parameter {name, unit,
/// nominal, estimate, sigma, observable[, truth][, bootstrap]} (truth from `truth`, the same
/// list order, when given; bootstrap {fit_estimate, fit_sigma, bias, spread, corrected} where
/// ParameterReport::bootstrap is set); SI units, a non-finite number as null.
std::string parametersJson(const std::vector<ParameterReport>& parameters,
                           const std::vector<ParameterReport>* truth = nullptr);

/// The forward model of identifyMachine: replaces record->imu and record->encoders by what
/// the machine `truth` would measure along T_c * Exp(deviation) (no noise, no quantisation).
/// For tests of the identification (exact data) and for residual checks. record->t and
/// record->commanded must be set.
void synthesizeRecord(CommissioningRecord* record, const fusion::MachineModel& truth, const DeviationSpline& deviation,
                      const IdentifyOptions& options);

}  // namespace hexapose::commission
