#pragma once
/// Error-state EKF of the IMU pose with one scalar update per strut encoder (issue 8): the
/// encoders are not turned into a pose first, each reading enters through the machine model
/// (machine_model.hpp)
///   z_k = l_k(T_b_p) + flex_k + c_k (flex_k - sag_k) - sag_k + backlash_k + n_k,
/// with flex_k the strut flex the bias-corrected IMU predicts at nominal compliance, c_k the
/// relative error of strut k's compliance (m / k_k) and backlash_k the drive's current offset.
/// c_k scales only the flex beyond the controller's static sag compensation: at rest a
/// compliance error is indistinguishable from a pose offset, and is left to the pose there.
///
/// Nominal state: R_b_i, v_b_i, p_b_i, b_a, b_g (as PoseEkf), backlash offsets [m] and
/// compliance scale errors [-]. Error state (27), blocks at the index constants below:
///   dtheta (in i, right perturbation), dv, dp (in b), db_a, db_g, d backlash, d c.
/// The navigation block propagates as PoseEkf's (ekf.hpp); backlash and compliance are random
/// walks (slowly varying parameters). Every call is allocation-free and noexcept.
#include "hexapose/fusion/ekf.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::fusion {

namespace strut_ekf {
constexpr int kTheta = 0, kVel = 3, kPos = 6, kAccelBias = 9, kGyroBias = 12;
constexpr int kBacklash = 15;    ///< six backlash offsets [m]
constexpr int kCompliance = 21;  ///< six relative compliance errors c_k [-]
constexpr int kTimeOffset = 27;  ///< residual IMU lag behind the encoders [s]
constexpr int kStates = 28;
constexpr int kParameters = kStates - 15;  ///< the random-walk parameter states after the navigation block
/// The consider analysis (StrutEkfOptions::consider_analysis) carries the states and, after
/// them, errors no filter state holds (never moved by an update): the platform's CoM in p [m],
/// its inertia over mass (the three principal G_j, in p) [m^2], each strut's damping time c_k /
/// k_k [s], and each encoder's quantisation error [m] (a Gauss-Markov error that follows the
/// strut's motion: StrutEkfOptions::analysis_quantisation).
constexpr int kAnalysisCg = kStates;
constexpr int kAnalysisInertia = kAnalysisCg + 3;
constexpr int kAnalysisDamping = kAnalysisInertia + 3;
constexpr int kAnalysisQuantisation = kAnalysisDamping + 6;
/// Two unused (zero) entries pad the analysis to 48, a multiple of the vector width: fixed-size
/// columns of 31 doubles had not vectorised (callgrind, hexapod-100mm: 127 k instructions per
/// step at 31, 32 at the padding).
constexpr int kAnalysisStates = kAnalysisQuantisation + 6 + 2;
static_assert(kAnalysisStates % 4 == 0, "the analysis's columns are a whole number of vectors");
}  // namespace strut_ekf

using MatS = Eigen::Matrix<double, strut_ekf::kStates, strut_ekf::kStates>;
using VecS = Eigen::Matrix<double, strut_ekf::kStates, 1>;
using RowS = Eigen::Matrix<double, 1, strut_ekf::kStates>;
using StrutJacobian = Eigen::Matrix<double, 6, strut_ekf::kStates>;  ///< d z / d dx, one row per strut
using MatA = Eigen::Matrix<double, strut_ekf::kAnalysisStates, strut_ekf::kAnalysisStates>;
using VecA = Eigen::Matrix<double, strut_ekf::kAnalysisStates, 1>;
using RowA = Eigen::Matrix<double, 1, strut_ekf::kAnalysisStates>;

/// The filter's nominal state.
struct StrutFilterState {
  imu::NavState nav;
  imu::ImuBias bias;
  StrutLengths backlash = StrutLengths::Zero();    ///< [m]
  StrutLengths compliance = StrutLengths::Zero();  ///< c_k, relative [-]
  /// The IMU's lag behind the encoders beyond what the caller's lead already undoes [s]: the
  /// navigation state describes the platform `time_offset` ago.
  double time_offset = 0.0;
};

/// x (+) dx: R Exp(dtheta), the rest additive.
StrutFilterState retract(const StrutFilterState& x, const VecS& dx) noexcept;

/// What the caller knows of the strut load at this instant (from the IMU and the model).
struct StrutLoadInput {
  StrutLengths flex = StrutLengths::Zero();  ///< flex at nominal compliance, damping included [m]
  Eigen::Matrix<double, 6, 3> d_flex_d_accel_bias = Eigen::Matrix<double, 6, 3>::Zero();  ///< [m / (m/s^2)]
  StrutLengths sag = StrutLengths::Zero();  ///< the controller's feed-forward at the commanded pose [m]
  /// d z / d time_offset: how fast the readings move now (J times the platform twist in p,
  /// plus the flex rate) [m/s].
  StrutLengths reading_rate = StrutLengths::Zero();
  /// d flex / d p_p_cg: the flex's sensitivity to the CoM (the consider analysis's) [m/m].
  Eigen::Matrix<double, 6, 3> d_flex_d_cg = Eigen::Matrix<double, 6, 3>::Zero();
  /// d flex / d inertia_over_mass: to the platform's three principal G_j (the analysis's) [m/m^2].
  Eigen::Matrix<double, 6, 3> d_flex_d_inertia = Eigen::Matrix<double, 6, 3>::Zero();
  /// d flex_k / d damping_time_k, strut k's flex to its own damping time: minus its flex rate
  /// (the analysis's) [m/s].
  StrutLengths d_flex_d_damping = StrutLengths::Zero();
};

/// The consider analysis's priors (1-sigma) of what no filter state holds, or holds with
/// another prior (StrutEkf::reset).
struct AnalysisPriors {
  StrutLengths compliance = StrutLengths::Zero();  ///< relative compliance errors c_k [-]
  Vec3 cg = Vec3::Zero();                          ///< CoM in p [m]
  Vec3 inertia = Vec3::Zero();                     ///< inertia over mass, G_j [m^2]
  StrutLengths damping = StrutLengths::Zero();     ///< damping times c_k / k_k [s]
};

/// The platform pose's tangent against the IMU's attitude and position errors of the state:
/// T_b_p (+) (rho, phi) with T_b_p = T_b_i T_i_p, rho = R_p_i (R_b_i^T dp - [p_i_p]x dtheta),
/// phi = R_p_i dtheta (R_p_i the IMU mount's rotation, p_i_p = T_i_p's translation).
struct PlatformTangent {
  Mat3 d_rho_d_theta, d_rho_d_p, d_phi_d_theta;
};
PlatformTangent platformTangent(const Mat3& R_p_i, const Vec3& p_i_p, const Mat3& R_b_i) noexcept;

/// Predicted encoder readings z(x) and their Jacobian H = dz / d dx for the IMU mount T_p_i
/// (T_b_p = T_b_i T_p_i^-1). The load is taken as given (its dependence on the pose is
/// second order); its dependence on b_a is d_flex_d_accel_bias.
void predictEncoders(const Geometry& geometry, const StrutFilterState& x, const StrutLoadInput& load, StrutLengths* z,
                     StrutJacobian* H) noexcept;

struct StrutEkfOptions {
  EkfOptions nav;                         ///< IMU noise, bias walks and initial sigmas (gate_chi2 unused)
  double backlash_random_walk = 1e-8;     ///< [m/sqrt(s)]
  double compliance_random_walk = 1e-3;   ///< [1/sqrt(s)]
  double time_offset_random_walk = 1e-7;  ///< [s/sqrt(s)]
  double strut_gate_chi2 = 25.0;          ///< 1-dof gate per strut (5 sigma)
  /// Compliance errors as consider (Schmidt) parameters: their covariance and correlations
  /// are carried and enter every gain, but an update never moves them (gain row zero), so
  /// the filter knows that the flex error of one strut persists over a whole acceleration
  /// instead of averaging it as white noise, without fitting a value motion barely shows.
  bool consider_compliance = false;
  /// The backlash offsets as consider parameters too: an update never moves them, they move
  /// only by reseedBacklash / shiftBacklash (the play operator: taken up at +-h, shifted with
  /// the motor inside the dead band). Once taken up the play is fixed, at rest and in a
  /// cruise alike, so an offset that may follow the updates takes up whatever pose error the
  /// other states cannot: with a gyro that holds the attitude, the attitude error.
  bool consider_backlash = false;
  /// Consider analysis (covariance only): beside the filter's own covariance, which makes the
  /// gains, carry the covariance of the error those gains actually leave (analysisCovariance):
  /// propagated with the same transition and the truth's process noise (the IMU's noise and bias
  /// walks; not the walks that only keep the filter's gains open: the parameters' and the rest
  /// hold's), updated in Joseph form with the filter's gain and each reading's true
  /// sensitivity and white noise (updateStruts), the compliance errors in it with their prior
  /// (reset) whether or not the filter carries them, and the CoM, inertia, damping and
  /// quantisation errors after the states (kAnalysisCg..., StrutLoadInput::d_flex_d_*,
  /// analysis_quantisation). The estimate is unchanged; the published
  /// covariance then holds what the filter's treatment leaves out (the compliance prior as
  /// white noise of the dynamic flex, the static c_k sag_k no update removes, the CoM's moment).
  /// Costs a second propagation and a rank-two update per scalar update.
  bool consider_analysis = false;
  /// The encoders' resolution (one count) [m] whose quantisation the analysis carries as one
  /// error per strut (kAnalysisQuantisation, variance resolution^2 / 12) instead of white noise:
  /// the quantiser's error is a function of the length, the same while the strut stands and new
  /// once it has moved by about a count, so from one cycle to the next it is first-order
  /// Gauss-Markov with the correlation rho_k = exp(-|dz_k| / resolution), dz_k the change of the
  /// reading z_k from the strut's last finite one (a count that stands is one error), or where
  /// either is missing the change of the filter's predicted reading from the last update's
  /// posterior (the motion it predicts, not its own correction), and rho 1 at rest (updateStruts' hold_backlash: the
  /// platform held, the reading stands): a constant reading is one constant error, which the pose fits, not white noise
  /// it averages. The readings' analysis_variance (updateStruts) then excludes it. 0: none (the quantisation white, in
  /// analysis_variance).
  double analysis_quantisation = 0.0;
  /// Keep the prior (state and covariance before the last update) for a smoother; costs a
  /// 27x27 copy per update, so off in the controller.
  bool keep_prior = false;
  /// nav as EkfOptions::isValid; the random walks finite and >= 0, the gate finite and > 0.
  bool isValid(std::string* why) const;
};

using MatNav = Eigen::Matrix<double, 15, 15>;  ///< the navigation block (pose, velocity, biases)

class StrutEkf {
 public:
  /// Throws std::invalid_argument naming the option when !options.isValid()
  /// ("StrutEkfOptions.strut_gate_chi2: must be finite and > 0, got 0").
  explicit StrutEkf(const StrutEkfOptions& options = {});

  /// Starts at `x` (x.nav.t must be sample.t) with sigmas of the options' nav block, and the
  /// given 1-sigma of the backlash offsets and compliance errors; with consider_analysis the
  /// analysis starts at the same covariance with the compliance errors' prior 1-sigma
  /// `analysis.compliance` where that is the larger, the CoM, inertia and damping errors with
  /// theirs, and the quantisation errors with resolution^2 / 12 (analysis_quantisation).
  void reset(const StrutFilterState& x, const imu::ImuSample& sample, const Vec3& accel_bias_sigma,
             const Vec3& gyro_bias_sigma, const StrutLengths& backlash_sigma, const StrutLengths& compliance_sigma,
             double time_offset_sigma = 0.0, const AnalysisPriors& analysis = {});

  /// Strapdown to the new sample and covariance propagation; `q_scale` >= 1 inflates the
  /// IMU noise (held samples, gaps, saturation); `model_accel_density2` [m^2/s^3] is added to
  /// the accelerometer's white-noise density squared (the IMU model's own errors, e.g. the
  /// mount rotation's prior times the acceleration), `model_gyro_density2` [rad^2/s] likewise
  /// to the gyro's (the mount rotation's prior times the rate). State unchanged unless Ok.
  EkfStatus propagate(const imu::ImuSample& sample, const Vec3& g_b, double q_scale = 1.0,
                      double model_accel_density2 = 0.0, double model_gyro_density2 = 0.0) noexcept;

  /// The strapdown's place while the platform is known to be at rest (a stationarity
  /// detector fired, pose_corrector.hpp): the pose and velocity are held, not integrated from
  /// the IMU sample, so its noise no longer drives them (Phi = I); the pose takes the residual
  /// motion the detector cannot exclude as random walks of density `position_walk`
  /// [m/sqrt(s)] and `rotation_walk` [rad/sqrt(s)]; biases and parameters walk as in
  /// propagate(). The sample is kept as the next propagate()'s start. Ok, or BadTimeStep when
  /// the sample is not after the last one (state unchanged).
  EkfStatus propagateStationary(const imu::ImuSample& sample, double position_walk, double rotation_walk) noexcept;

  /// Pseudo-measurements at rest, each a scalar update (after updateStruts, so that the prior
  /// a smoother keeps is the propagation's): zero velocity (ZUPT, 1-sigma `velocity_sigma`
  /// [m/s] per axis); the gyro sample as a measurement of its bias, w = b_g + n (ZARU, n of
  /// 1-sigma `gyro_sigma` [rad/s]); the accelerometer sample as one of the attitude and its
  /// bias, f = R_b_i^T (-g_b) + b_a + n (`accel_sigma` [m/s^2]; only b_a moves, the rest are
  /// consider states of this update: the encoders measure the tilt far better). A sigma <= 0 leaves that
  /// block out. Returns the number of scalar updates applied (a non-finite one is skipped).
  int updateStationary(const imu::ImuSample& sample, const Vec3& g_b, double velocity_sigma, double gyro_sigma,
                       double accel_sigma) noexcept;

  /// Sequential scalar updates of the struts with finite z and variance > 0; each strut's
  /// normalised innovation squared (NIS, r^2 / S) goes to nis[k] (NaN when skipped), and a
  /// strut whose NIS exceeds the gate is not used. Returns the number of struts used.
  /// `hold_backlash` (at rest): the backlash offsets are consider states of this update (at rest an
  /// offset is indistinguishable from a pose offset: it is left to the pose, as the encoders do).
  /// With consider_analysis: `analysis_variance` the readings' true white noise (nullptr: the
  /// variance; without what the filter adds for the parameters the analysis carries, the
  /// quantisation included when analysis_quantisation > 0), and
  /// `analysis_nis` each strut's NIS against the analysis's innovation variance (NaN: skipped).
  int updateStruts(const Geometry& geometry, const StrutLengths& z, const StrutLengths& variance,
                   const StrutLoadInput& load, StrutLengths* nis, bool hold_backlash = false,
                   const StrutLengths* analysis_variance = nullptr, StrutLengths* analysis_nis = nullptr) noexcept;

  /// A new backlash offset for strut k (after a reversal): value, 1-sigma, correlations cut.
  void reseedBacklash(int k, double value, double sigma) noexcept;
  /// Moves backlash offset k by `delta` (the motor travelled -delta inside the dead band:
  /// the reading stays, the offset reading - motor moves); its covariance is unchanged.
  void shiftBacklash(int k, double delta) noexcept;
  /// Keeps each backlash offset within +-bound_k.
  void clampBacklash(const StrutLengths& bound) noexcept;
  /// Re-centres the pose on a new value (a re-seed after a long gap or a lock-out) with the
  /// velocity v_b_i [m/s] (the platform may be moving: zero would be a velocity error of the
  /// whole feed rate), the pose and velocity variances set to the given sigmas and their
  /// correlations cut.
  void reseedPose(const Pose& T_b_i, double t, const imu::ImuSample& sample, double rotation_sigma,
                  double position_sigma, double velocity_sigma, const Vec3& v_b_i) noexcept;
  /// The same at rest (velocity zero).
  void reseedPose(const Pose& T_b_i, double t, const imu::ImuSample& sample, double rotation_sigma,
                  double position_sigma, double velocity_sigma) noexcept;

  const StrutFilterState& x() const noexcept { return x_; }
  const imu::NavState& state() const noexcept { return x_.nav; }
  const imu::ImuBias& bias() const noexcept { return x_.bias; }
  /// The filter's own covariance (the one its gains are made of).
  const MatS& covariance() const noexcept { return P_; }
  /// The consider analysis's covariance of the error of the states (options.consider_analysis),
  /// else covariance(); a copy (off the control path).
  MatS analysisCovariance() const noexcept {
    return options_.consider_analysis ? MatS(P_true_.topLeftCorner<strut_ekf::kStates, strut_ekf::kStates>()) : P_;
  }
  /// The analysis with its own parameters after the states (strut_ekf::kAnalysisCg).
  const MatA& analysisCovarianceWithParameters() const noexcept { return P_true_; }
  /// Transition of the error state over the last propagate: the navigation block; the
  /// parameter blocks (backlash, compliance) are random walks (identity).
  const MatNav& lastTransition() const noexcept { return Phi_; }
  /// State and covariance before the last updateStruts (only with options.keep_prior).
  const StrutFilterState& priorState() const noexcept { return x_prior_; }
  const MatS& priorCovariance() const noexcept { return P_prior_; }
  const imu::ImuSample& lastSample() const noexcept { return last_sample_; }
  /// Largest NIS of the last update (for compatibility with PoseEkf::lastMahalanobis2).
  double lastMahalanobis2() const noexcept { return last_d2_; }

 private:
  using ConsiderMask = Eigen::Matrix<bool, strut_ekf::kStates, 1>;
  /// One scalar update with row h and innovation r, applied at once (Schmidt: the states in
  /// `consider` are not moved); false when its innovation variance is not positive and finite.
  bool scalarUpdate(const RowS& h, double r, double variance, const ConsiderMask& consider) noexcept;
  /// Adds the parameter states' random walks over dt to P and the analysis (propagate and
  /// propagateStationary); walkParameters to one of them, with_parameter_walks false: the IMU
  /// biases' walks only (the analysis: the truth's).
  void addParameterWalks(double dt) noexcept;
  template <int N>
  void walkParameters(Eigen::Matrix<double, N, N>* P, double dt, bool with_parameter_walks) const noexcept;
  /// Phi_ P Phi_^T plus the IMU noise qa, qg [per step] on velocity and attitude.
  template <int N>
  void propagateCovariance(Eigen::Matrix<double, N, N>* P, double dt, double qa, double qg) const noexcept;
  /// h P_true h^T + variance, with P_true h^T to PHt.
  double analysisInnovationVariance(const RowA& h, double variance, VecA* PHt) const noexcept;
  /// The analysis's Joseph update with the filter's gain K (PHt = P_true h^T, S its innovation variance).
  void josephUpdate(const VecS& K, const VecA& PHt, double S) noexcept;
  /// The analysis's upper triangle from its lower one: symmetric again after a batch of updates.
  void mirrorAnalysis() noexcept;
  /// The quantisation errors' Gauss-Markov step to the readings `z` (NaN: the predicted ones
  /// `z_pred` measure the motion; analysis_quantisation).
  void decorrelateQuantisation(const StrutLengths& z_pred, const StrutLengths& z) noexcept;

  StrutEkfOptions options_;
  StrutFilterState x_;
  imu::ImuSample last_sample_;
  MatS P_ = MatS::Identity();
  MatA P_true_ = MatA::Identity();  ///< the consider analysis's covariance (options_.consider_analysis)
  MatNav Phi_ = MatNav::Identity();
  StrutFilterState x_prior_;
  MatS P_prior_ = MatS::Identity();
  double last_d2_ = 0.0;
  StrutLengths last_z_pred_ = StrutLengths::Zero();    ///< the analysis's last predicted readings [m]
  bool have_z_pred_ = false;                           ///< last_z_pred_ is set (since reset)
  StrutLengths last_z_ = StrutLengths::Constant(NAN);  ///< each strut's last finite reading [m] (the analysis's)
  ConsiderMask consider_;                              ///< states an update never moves (Schmidt)
  bool any_consider_ = false;
};

}  // namespace hexapose::fusion
