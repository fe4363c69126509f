#pragma once
/// The hexapod machine plant: the upper platform a rigid body (mass m, inertia I_cg about
/// its centre of mass at p_p_cg in p) held by six elastic struts, each driven by a servo
/// that follows its commanded length. Integrated with CVODE.
///
/// Two descriptions of one machine (issue 9): the top-level fields of HexapodScenario are
/// the *nominal* machine, what a user knows from the drawing, the data sheets and the
/// controller's configuration (nominal() collects them: the only part an estimator may
/// read); `as_built` holds how the real machine differs (per-strut stiffness and damping,
/// the CoM off the platform origin, the true mass and inertia, per-strut backlash, the
/// IMU's true mount and its time offset): the simulator's truth. An empty as_built is the
/// nominal machine, and then the plant is bit for bit the one before as_built existed.
///
/// State: p_b_p (the platform origin), q_b_p (unit quaternion), v_b (velocity of p in b),
/// w_p (rate in p), and the six motor-side lengths l_m. With l_k, u_k the actual strut
/// lengths and unit vectors (inverse.hpp) and J the right-perturbation Jacobian (rows
/// [u_k^T, (P_k x u_k)^T], so Q = J^T F is the struts' wrench on p about p's origin, in p):
///   l_m' = l_c' + w_s (l_c + d + c_ctl - l_m)            servo with velocity feed-forward
///   F_k  = k_k (l_m,k - l_k) + c_k (l_m,k' - l_k')        strut force (> 0 pushes P_k away from B_k)
/// Newton-Euler about the CoM r = p_p_cg (Q = (Q_f, Q_t) in p; gravity acts at the CoM):
///   CoM:  a_b_cg = a_b_p + R (dw x r + w x (w x r))
///   m a_b_cg = R Q_f + m g_b                               (Newton)
///   I_cg dw + w x I_cg w = Q_t - r x Q_f                   (Euler: the struts' moment about the CoM)
/// so  dw = I_cg^-1 (Q_t - r x Q_f - w x I_cg w),  a_b_p = R Q_f / m + g_b - R (dw x r + w x (w x r)).
/// At rest this is the statics J^T F = W with W = (-m R^T g_b, -m r x R^T g_b): the moment
/// of the weight about p's origin, which the off-centre CoM adds.
/// l_c is the commanded length (IK of the commanded pose), c_ctl a ServoController's
/// correction (closed loop only) and d the controller's gravity-sag feed-forward,
/// d = J^-T (-m_ff R^T g_b, 0) / k_ff at the commanded pose with the controller's own
/// configured mass m_ff and stiffness k_ff (nominal values, not the truth: the true machine
/// therefore rests a little off the commanded pose).
/// The nominal strut stiffness k and damping c come from the nominal lowest structural mode
/// at the home pose (mode_hz, damping_ratio): K = k J^T J, M = diag(m, m, m, I); k scales K
/// so the lowest generalized eigenvalue is (2 pi mode_hz)^2; c = 2 zeta k / (2 pi mode_hz).
/// The truth: k_k = k * stiffness_factor_k, c_k = c * damping_factor_k.
///
/// Encoders read the motor side through each strut's backlash and quantisation and report
/// the length the controller infers from it, l_m - d: they never see the elastic deflection,
/// so at rest z_k = l_k + F_k / k_k - d_k + backlash offset (machine_model.hpp's model).
/// The IMU (sensor_model.hpp) sits at its true mount: axes R_p_i Exp(imu_mount_rotation),
/// position T_p_i.p + imu_lever_arm_error; the sample stamped t measures the motion at
/// t - imu_time_offset (CVODE's dense output at that instant, exact to the integration
/// tolerance); its exact input is exactImuSample of the integrated rigid motion, gravity g_b
/// from gravity.hpp at the geometry's site.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hexapose/imu/imu_types.hpp"
#include "hexapose/imu/sensor_model.hpp"
#include "hexapose/kinematics/geometry.hpp"
#include "hexapose/sim/profile.hpp"
#include "hexapose/sim/simulation.hpp"

namespace hexapose::sim {

/// A continuous circular TCP contour (issue 10): the TCP runs on a circle of `radius` [m]
/// in the x-y plane of b through the move's start point (centre = start - radius x_b,
/// counter-clockwise seen from +z), at the path speed `speed` [m/s], for `duration` [s],
/// never stopping: the angular rate ramps up from rest as a quintic smooth step over `ramp`
/// [s] (acceleration and jerk continuous), then stays constant. The attitude oscillates
/// about `tilt_axis` (unit, in the TCP frame) by tilt_amplitude sin(2 pi tilt_frequency t)
/// [rad, Hz], faded in by the same smooth step. It ends the scenario while still moving,
/// so it must be the last move (dwell 0).
struct CircleSpec {
  double radius = 0.05;    ///< [m]
  double speed = 0.1;      ///< path speed [m/s]
  double duration = 60.0;  ///< [s], the ramp included
  double ramp = 2.0;       ///< [s]
  Vec3 tilt_axis = Vec3::UnitX();
  double tilt_amplitude = 0.0;  ///< [rad]
  double tilt_frequency = 0.0;  ///< [Hz]
  bool isValid(std::string* why) const;
};

enum class MoveKind { PointToPoint, Circle };

/// A TCP move. PointToPoint: from the previous target (the home TCP pose at first) to the
/// TCP pose `position` (in b [m]) with the attitude `rpy` [rad] (R_b_p, the TCP frame is
/// parallel to p), along a straight line with a slerp of the attitude, both following one
/// profile (the jerk-limited one applies to the path length; a pure rotation uses the
/// quintic with `profile.duration`), then `dwell` [s] at rest. Circle: the contour of
/// `circle` from the previous target (position and rpy unused).
struct TcpMove {
  Vec3 position = Vec3::Zero();
  Vec3 rpy = Vec3::Zero();
  ProfileSpec profile;
  double dwell = 0.0;
  MoveKind kind = MoveKind::PointToPoint;
  CircleSpec circle;
};

/// How the real machine differs from the nominal one: the simulator's truth. Defaults are
/// "as drawn" (no deviation).
struct HexapodAsBuilt {
  double platform_mass = 0.0;               ///< true moving mass [kg]; 0 = the nominal
  Vec3 platform_inertia = Vec3::Zero();     ///< true principal inertia about the CoM, in p [kg m^2]; 0 = nominal
  Vec3 p_p_cg = Vec3::Zero();               ///< true centre of mass in p [m]
  Vec6 stiffness_factor = Vec6::Ones();     ///< k_k / k (nominal) per strut [-]
  Vec6 damping_factor = Vec6::Ones();       ///< c_k / c (nominal) per strut [-]
  std::optional<Vec6> backlash;             ///< per-strut play [m]; none = the nominal encoder's
  Vec3 imu_mount_rotation = Vec3::Zero();   ///< true IMU axes R_p_i Exp(this) [rad, rotation vector]
  Vec3 imu_lever_arm_error = Vec3::Zero();  ///< true p_p_i - nominal p_p_i [m]
  double imu_time_offset = 0.0;             ///< IMU clock lag (band limit after it) [s], in [0, 1/rate]
  /// Where each drive's play stands at t = 0: encoder reading - motor side [m], clamped to
  /// +-backlash_k / 2 (0: centred, as after a reversal of half the play).
  Vec6 backlash_offset = Vec6::Zero();
  bool isValid(std::string* why) const;
};

/// What a user knows about the machine (drawing, data sheets, controller configuration):
/// the only description an estimator, a commissioning start or a correction law may use.
struct HexapodNominal {
  double platform_mass = 0.0;            ///< [kg]
  Vec3 platform_inertia = Vec3::Zero();  ///< principal moments about the CoM in p [kg m^2]
  Vec3 p_p_cg = Vec3::Zero();            ///< the drawing's CoM: the platform origin [m]
  double mode_hz = 0.0;                  ///< lowest structural mode at home [Hz]
  double damping_ratio = 0.0;            ///< [-]
  double strut_stiffness = 0.0;          ///< one k for all struts [N/m], from mode_hz
  double strut_damping = 0.0;            ///< one c [N s/m], from damping_ratio
  double servo_bandwidth_hz = 0.0;
  double encoder_resolution = 0.0;  ///< [m]
  double encoder_backlash = 0.0;    ///< data-sheet play [m]
  Pose T_p_i;                       ///< the geometry's IMU mount
  double sag_mass = 0.0;            ///< controller's sag feed-forward mass [kg]; 0: no feed-forward
  double sag_stiffness = 0.0;       ///< controller's sag feed-forward stiffness [N/m]
};

/// One line of a process force on the tool (a cutting force at a tooth-passing frequency):
/// F_b(t) = force_b sin(2 pi frequency_hz t), in b, applied at the TCP. The environment, not
/// the machine: no estimator knows it, and the flex it causes is not the inertial flex the
/// machine model predicts from the IMU.
struct ToolForceLine {
  double frequency_hz = 0.0;    ///< > 0, below the sample rate's Nyquist frequency [Hz]
  Vec3 force_b = Vec3::Zero();  ///< amplitude per axis of b [N]
};

struct HexapodScenario {
  std::string name = "hexapod-100mm";
  Geometry geometry = defaultMachineToolGeometry();
  double sample_rate_hz = 1000.0;
  double rest_before = 0.5;    ///< [s]
  std::vector<TcpMove> moves;  ///< may be empty (the machine stays at home)
  // The nominal machine (what the user knows); the truth adds as_built.
  double platform_mass = 60.0;                  ///< [kg]
  Vec3 platform_inertia = Vec3(2.0, 2.0, 3.5);  ///< principal moments about the CoM in p [kg m^2]
  double mode_hz = 40.0;
  double damping_ratio = 0.03;
  double servo_bandwidth_hz = 30.0;
  bool gravity_compensation = true;  ///< the controller's sag feed-forward on
  double sag_mass = 0.0;             ///< its configured mass [kg]; 0 = platform_mass
  double sag_stiffness = 0.0;        ///< its configured stiffness [N/m]; 0 = the nominal k
  EncoderModel encoder;              ///< nominal resolution and backlash (as_built may override the backlash)
  HexapodAsBuilt as_built;           ///< the truth's deviations (simulator only)
  imu::ImuModel imu;
  double power_on_time = 7200.0;  ///< time since power-on at run 1's t = 0 [s]
  double run_interval = 60.0;     ///< between runs [s]
  double zero_input_duration = 7200.0;
  double zero_input_rate_hz = 1.0;
  IntegratorOptions integrator;
  /// Start displaced from the commanded pose by T_home * Exp(xi) (right perturbation,
  /// pose.hpp), motor sides at the commanded lengths: for ring-down tests. Zero normally.
  Vec6 initial_perturbation = Vec6::Zero();
  /// A process force on the tool, summed over its lines (empty: none; every run without it
  /// is bit for bit the plant before it).
  std::vector<ToolForceLine> tool_force;

  double duration() const;
  /// The nominal machine: what an estimator may know (never as_built).
  HexapodNominal nominal() const;
  /// Checks every parameter and that the commanded struts stay inside the stroke over the
  /// whole trajectory (sampled every 2 ms); on failure returns false and says why.
  bool isValid(std::string* why) const;
};

/// The commanded trajectory of a scenario: TCP and platform poses and strut lengths.
class CommandedTrajectory {
 public:
  explicit CommandedTrajectory(const HexapodScenario& scenario);
  double duration() const { return duration_; }
  /// Commanded platform pose at t [s], and optionally its twist (R^T v [m/s], w_p [rad/s])
  /// in the right-perturbation coordinates.
  Pose platformPose(double t, Vec6* xi_dot = nullptr) const;

 private:
  struct Segment {
    double t0 = 0.0, t1 = 0.0;
    Pose T_b_tcp_start;
    Vec3 dp = Vec3::Zero(), dphi = Vec3::Zero();
    Profile profile;
    double scale = 1.0;  // profile distance -> fraction of the move
    bool circle = false;
    CircleSpec spec;
  };
  /// The circle segment's TCP pose at tau [s] after its start, with v_b_tcp and w (in tcp).
  static Pose circlePose(const Segment& seg, double tau, Vec3* v_b_tcp, Vec3* w_tcp);
  Vec3 p_p_tcp_;
  Pose T_b_tcp_home_;
  std::vector<Segment> segments_;
  double duration_ = 0.0;
};

/// What a servo controller sees at one 1 kHz cycle t_i = i / sample_rate_hz: the IMU and
/// encoder samples of that instant (as the run records them), the commanded platform pose
/// and its IK lengths l_c(t_i) (without any correction), and the correction the struts
/// track during this cycle (the one returned at cycle i - 1). Pointers valid during the call.
struct ServoCycle {
  size_t index = 0;                                  ///< i
  double t = 0.0;                                    ///< [s]
  const imu::ImuSample* imu = nullptr;               ///< measured sample stamped t
  const StrutLengths* encoders = nullptr;            ///< encoder readings [m]
  const Pose* T_b_p_commanded = nullptr;             ///< commanded platform pose
  const StrutLengths* commanded_lengths = nullptr;   ///< l_c(t) [m], uncorrected
  const StrutLengths* applied_correction = nullptr;  ///< active during [t_i, t_i+1) [m]
};

/// A controller inside the plant's servo cycle (issue 10). cycle() returns the strut-length
/// correction [m] computed from cycle i's samples; the plant adds it to the struts' commanded
/// lengths from cycle i + 1 on (one-sample delay: it is held constant over [t_i+1, t_i+2) and
/// the servo follows it with its own bandwidth). `correction` is zero on entry. Called in the
/// 1 kHz path: must not allocate, throw or log. A non-finite correction stops the run with
/// SimStatus::NonFinite.
class ServoController {
 public:
  virtual ~ServoController() = default;
  virtual void cycle(const ServoCycle& in, StrutLengths* correction) noexcept = 0;
};

/// One run sampled at sample_rate_hz from t = 0. All vectors have the same length.
struct HexapodRunResult {
  SimSummary summary;
  std::vector<double> t;                  ///< [s]
  std::vector<Pose> T_b_p;                ///< truth platform pose
  std::vector<Pose> T_b_tcp;              ///< truth TCP pose (attitude of p)
  std::vector<Pose> T_b_p_commanded;      ///< commanded platform pose
  std::vector<StrutLengths> commanded;    ///< lengths the servos track: l_c + corrections [m]
  std::vector<StrutLengths> lengths;      ///< true strut lengths (IK of the truth pose) [m]
  std::vector<StrutLengths> encoders;     ///< encoder readings [m]
  std::vector<imu::ImuSample> imu;        ///< measured six-axis samples
  std::vector<imu::ImuSample> imu_exact;  ///< the exact ones (sensor input)
  /// The bias terms each measured sample carried (imu::ImuSensor::lastBias: the constant, the
  /// switch-on drift, the Gauss-Markov and random-walk states; f_i accel, w_i gyro), the truth
  /// of a fitted bias over the record (commission::trueMachineModel).
  std::vector<imu::ImuSample> imu_bias;
  /// The controller's correction active at sample i (returned at cycle i - 1; zero at i = 0
  /// and in open loop) [m].
  std::vector<StrutLengths> corrections;
  imu::Vec3 g_b = imu::Vec3::Zero();  ///< gravity used [m/s^2]
  double time_since_power_on = 0.0;   ///< at t = 0 [s]
};

/// The nominal strut stiffness k [N/m] and damping c [N s/m] the scenario's nominal mode
/// implies (the truth's are k * as_built.stiffness_factor, c * as_built.damping_factor).
struct StrutProperties {
  double stiffness = 0.0, damping = 0.0;
};
StrutProperties strutProperties(const HexapodScenario& scenario);
/// The true per-strut stiffness [N/m] and damping [N s/m] (nominal times as_built factors).
void trueStrutProperties(const HexapodScenario& scenario, Vec6* stiffness, Vec6* damping);
/// The nominal machine's undamped natural frequencies [Hz] at the home pose, ascending, with mode shapes
/// (columns, right-perturbation coordinates (rho, phi)).
void structuralModes(const HexapodScenario& scenario, Vec6* frequencies_hz, Mat66* shapes);

/// Runs the plant once. `run` (0-based) sets the power-on time and, with `seed`, the random
/// streams. Deterministic for (scenario, seed, run). Precondition: scenario.isValid().
/// With a `controller` (closed loop) the integrator stops at every sample time (CVODE stop
/// time), so a correction that starts at t_i+1 never reaches back into an interval already
/// integrated; without one (nullptr) the plant runs open loop exactly as before the hook.
HexapodRunResult runHexapod(const HexapodScenario& scenario, uint64_t seed, int run = 0,
                            ServoController* controller = nullptr);

/// The static six-axis record at the home pose from power-on (1-s samples, see
/// simulateZeroInput in strut_bed.hpp).
std::vector<imu::ImuSample> simulateHexapodZeroInput(const HexapodScenario& scenario, uint64_t seed);

}  // namespace hexapose::sim
