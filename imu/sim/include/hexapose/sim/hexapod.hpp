#pragma once
/// The hexapod machine plant: the upper platform a rigid body (mass m, inertia I about its
/// centre of mass, which sits at the platform origin) held by six elastic struts, each
/// driven by a servo that follows its commanded length. Integrated with CVODE.
///
/// State: p_b_p, q_b_p (unit quaternion), v_b (velocity of p in b), w_p (rate in p), and
/// the six motor-side lengths l_m. With l_k, n_k the actual strut lengths and unit vectors
/// (inverse.hpp) and J the right-perturbation Jacobian (rows [u_k^T, (P_k x u_k)^T]):
///   l_m' = l_c' + w_s (l_c + d - l_m)                servo with velocity feed-forward
///   F_k  = k (l_m,k - l_k) + c (l_m,k' - l_k')        strut force (> 0 pushes P_k away from B_k)
///   m v' = R_b_p (J^T F)_force + m g_b,    I w' + w x I w = (J^T F)_torque
/// where l_c is the commanded length (IK of the commanded pose) and d = F_static / k the
/// controller's gravity-sag feed-forward: F_static solves J^T F = -(m R^T g_b, 0) at the
/// commanded pose, so at rest the platform sits exactly at the commanded pose.
/// k and c come from the configured lowest structural mode at the home pose (mode_hz,
/// damping_ratio): K = k J^T J, M = diag(m, m, m, I); k scales K so the lowest generalized
/// eigenvalue is (2 pi mode_hz)^2; c = 2 zeta k / (2 pi mode_hz) (zeta at that mode).
///
/// Encoders read the motor side through the drive's backlash and quantisation and report
/// the length the controller infers from it, l_m - d: they never see the elastic deflection.
/// The IMU (sensor_model.hpp) sits at Geometry::T_p_i; its exact input is exactImuSample of
/// the integrated rigid motion, gravity g_b from gravity.hpp at the geometry's site.
#include <cstdint>
#include <string>
#include <vector>

#include "hexapose/imu/imu_types.hpp"
#include "hexapose/imu/sensor_model.hpp"
#include "hexapose/kinematics/geometry.hpp"
#include "hexapose/sim/profile.hpp"
#include "hexapose/sim/simulation.hpp"

namespace hexapose::sim {

/// A point-to-point TCP move: from the previous target (the home TCP pose at first) to
/// the TCP pose `position` (in b [m]) with the attitude `rpy` [rad] (R_b_p, the TCP frame
/// is parallel to p), along a straight line with a slerp of the attitude, both following
/// one profile (the jerk-limited one applies to the path length; a pure rotation uses
/// the quintic with `profile.duration`), then `dwell` [s] at rest.
struct TcpMove {
  Vec3 position = Vec3::Zero();
  Vec3 rpy = Vec3::Zero();
  ProfileSpec profile;
  double dwell = 0.0;
};

struct HexapodScenario {
  std::string name = "hexapod-100mm";
  Geometry geometry = defaultMachineToolGeometry();
  double sample_rate_hz = 1000.0;
  double rest_before = 0.5;                     ///< [s]
  std::vector<TcpMove> moves;                   ///< may be empty (the machine stays at home)
  double platform_mass = 60.0;                  ///< [kg]
  Vec3 platform_inertia = Vec3(2.0, 2.0, 3.5);  ///< principal moments in p [kg m^2]
  double mode_hz = 40.0;
  double damping_ratio = 0.03;
  double servo_bandwidth_hz = 30.0;
  bool gravity_compensation = true;
  EncoderModel encoder;
  imu::ImuModel imu;
  double power_on_time = 7200.0;  ///< time since power-on at run 1's t = 0 [s]
  double run_interval = 60.0;     ///< between runs [s]
  double zero_input_duration = 7200.0;
  double zero_input_rate_hz = 1.0;
  IntegratorOptions integrator;
  /// Start displaced from the commanded pose by T_home * Exp(xi) (right perturbation,
  /// pose.hpp), motor sides at the commanded lengths: for ring-down tests. Zero normally.
  Vec6 initial_perturbation = Vec6::Zero();

  double duration() const;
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
  };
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
  /// The controller's correction active at sample i (returned at cycle i - 1; zero at i = 0
  /// and in open loop) [m].
  std::vector<StrutLengths> corrections;
  imu::Vec3 g_b = imu::Vec3::Zero();  ///< gravity used [m/s^2]
  double time_since_power_on = 0.0;   ///< at t = 0 [s]
};

/// Strut stiffness k [N/m] and damping c [N s/m] the scenario's mode implies.
struct StrutProperties {
  double stiffness = 0.0, damping = 0.0;
};
StrutProperties strutProperties(const HexapodScenario& scenario);
/// Undamped natural frequencies [Hz] at the home pose, ascending, with mode shapes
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
