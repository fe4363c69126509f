#include "hexapose/sim/hexapod.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cvode_integrator.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "zero_input.hpp"

namespace hexapose::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kStates = 19;  // p(3) q(4) v(3) w(3) l_m(6)

imu::Vec3 gravityOf(const Geometry& g) {
  return imu::gravityInBase(g.site.latitude_rad, g.site.height_m, g.R_level_b, g.site.gravity);
}

Vec6 massDiagonal(const HexapodScenario& s) {
  Vec6 m;
  m << s.platform_mass, s.platform_mass, s.platform_mass, s.platform_inertia;
  return m;
}

double trueMass(const HexapodScenario& s) {
  return s.as_built.platform_mass > 0.0 ? s.as_built.platform_mass : s.platform_mass;
}

Vec3 trueInertia(const HexapodScenario& s) {
  return (s.as_built.platform_inertia.array() > 0.0).all() ? s.as_built.platform_inertia : s.platform_inertia;
}

struct PlantModel {
  const HexapodScenario* s = nullptr;
  CommandedTrajectory trajectory;
  StrutLengths k = StrutLengths::Zero(), c = StrutLengths::Zero();  // true per-strut [N/m], [N s/m]
  double w_servo = 0.0;
  double mass = 0.0;                   // true moving mass [kg]
  double sag_mass = 0.0, sag_k = 0.0;  // the controller's feed-forward configuration
  Vec3 r_cg = Vec3::Zero();            // true CoM in p [m]
  bool cg_offset = false;
  Vec3 g_b = Vec3::Zero();
  Mat3 I = Mat3::Identity(), I_inv = Mat3::Identity();  // true, about the CoM

  explicit PlantModel(const HexapodScenario& scenario) : s(&scenario), trajectory(scenario) {
    Vec6 k_true, c_true;
    trueStrutProperties(scenario, &k_true, &c_true);
    k = k_true;
    c = c_true;
    w_servo = kTwoPi * scenario.servo_bandwidth_hz;
    g_b = gravityOf(scenario.geometry);
    mass = trueMass(scenario);
    const Vec3 inertia = trueInertia(scenario);
    I = inertia.asDiagonal();
    I_inv = inertia.cwiseInverse().asDiagonal();
    r_cg = scenario.as_built.p_p_cg;
    cg_offset = !r_cg.isZero(0.0);
    const HexapodNominal nominal = scenario.nominal();
    sag_mass = nominal.sag_mass;
    sag_k = nominal.sag_stiffness;
  }

  /// Commanded lengths, their rate, and the gravity-sag feed-forward d at time t.
  void command(double t, StrutLengths* l_c, StrutLengths* dl_c, StrutLengths* sag, Pose* T_c = nullptr) const {
    Vec6 xi_dot;
    const Pose T = trajectory.platformPose(t, &xi_dot);
    Mat66 J;
    *l_c = inverseKinematics(s->geometry, T, nullptr, &J);
    *dl_c = J * xi_dot;
    if (sag_mass > 0.0 && sag_k > 0.0) {
      Vec6 wrench;
      wrench << -sag_mass * (T.R.transpose() * g_b), Vec3::Zero();
      *sag = Eigen::PartialPivLU<Mat66>(J.transpose()).solve(wrench) / sag_k;
    } else {
      sag->setZero();
    }
    if (T_c != nullptr) *T_c = T;
  }

  /// The struts' wrench on p plus the weight's, about p's origin in p, at rest with the
  /// motor sides at l_m (zero at static equilibrium), and J.
  Vec6 staticResidual(const Pose& T, const StrutLengths& l_m, Mat66* J) const {
    const StrutLengths l = inverseKinematics(s->geometry, T, nullptr, J);
    const StrutLengths F = k.cwiseProduct(l_m - l);
    const Vec3 f_weight = mass * (T.R.transpose() * g_b);
    Vec6 W;
    W << f_weight, r_cg.cross(f_weight);
    return J->transpose() * F + W;
  }

  static Pose poseOf(const double* y) {
    const Eigen::Quaterniond q(y[3], y[4], y[5], y[6]);
    return {q.normalized().toRotationMatrix(), Vec3(y[0], y[1], y[2])};
  }

  // CVODE evaluates the right-hand side several times at one t (Newton iterations,
  // difference Jacobians): the command depends on t only, so keep the last one.
  bool closed_loop = false;
  StrutLengths correction = StrutLengths::Zero();  // active set-point correction [m]

  mutable double cached_t = std::numeric_limits<double>::quiet_NaN();
  mutable StrutLengths cached_l_c, cached_dl_c, cached_sag;

  void derivative(double t, const double* y, double* dy) const {
    if (t != cached_t) {
      command(t, &cached_l_c, &cached_dl_c, &cached_sag);
      cached_t = t;
    }
    const StrutLengths& l_c = cached_l_c;
    const StrutLengths& dl_c = cached_dl_c;
    const StrutLengths& sag = cached_sag;
    const Pose T = poseOf(y);
    const Eigen::Map<const Vec3> v(y + 7), w(y + 10);
    const Eigen::Map<const StrutLengths> l_m(y + 13);
    Mat66 J;
    const StrutLengths l = inverseKinematics(s->geometry, T, nullptr, &J);
    Vec6 xi_dot;
    xi_dot << T.R.transpose() * v, w;
    const StrutLengths dl = J * xi_dot;
    // Closed loop: the controller's correction, piecewise constant per cycle, joins the
    // servo's set-point (no feed-forward of its rate: the servo follows a step with w_servo).
    const StrutLengths dl_m = closed_loop ? StrutLengths(dl_c + w_servo * (l_c + sag + correction - l_m))
                                          : StrutLengths(dl_c + w_servo * (l_c + sag - l_m));
    const StrutLengths F = k.cwiseProduct(l_m - l) + c.cwiseProduct(dl_m - dl);
    Vec6 Q = J.transpose() * F;
    if (!s->tool_force.empty()) {  // the process force at the TCP: its wrench about p's origin, in p
      Vec3 f_b = Vec3::Zero();
      for (const ToolForceLine& line : s->tool_force) f_b += line.force_b * std::sin(kTwoPi * line.frequency_hz * t);
      const Vec3 f_p = T.R.transpose() * f_b;
      Q.head<3>() += f_p;
      Q.tail<3>() += s->geometry.p_p_tcp.cross(f_p);
    }
    Eigen::Map<Vec3> dp_out(dy);
    dp_out = v;
    const Eigen::Quaterniond q(y[3], y[4], y[5], y[6]);
    const Eigen::Quaterniond dq = q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z());
    dy[3] = 0.5 * dq.w();
    dy[4] = 0.5 * dq.x();
    dy[5] = 0.5 * dq.y();
    dy[6] = 0.5 * dq.z();
    if (cg_offset) {  // Newton-Euler about the CoM (header), p's origin off the CoM
      const Vec3 dw = I_inv * (Q.tail<3>() - r_cg.cross(Q.head<3>()) - w.cross(I * w));
      Eigen::Map<Vec3>(dy + 7) = T.R * Q.head<3>() / mass + g_b - T.R * (dw.cross(r_cg) + w.cross(w.cross(r_cg)));
      Eigen::Map<Vec3>(dy + 10) = dw;
    } else {
      Eigen::Map<Vec3>(dy + 7) = T.R * Q.head<3>() / mass + g_b;
      Eigen::Map<Vec3>(dy + 10) = I_inv * (Q.tail<3>() - w.cross(I * w));
    }
    Eigen::Map<StrutLengths>(dy + 13) = dl_m;
  }
};

/// The IMU where it really sits: axes R_p_i Exp(mount rotation error), lever arm + error.
imu::ImuMount trueImuMount(const HexapodScenario& s) {
  imu::ImuMount m{s.geometry.T_p_i.R, s.geometry.T_p_i.p};
  if (!s.as_built.imu_mount_rotation.isZero(0.0)) m.R_p_i = m.R_p_i * expSO3(s.as_built.imu_mount_rotation);
  m.p_p_i += s.as_built.imu_lever_arm_error;
  return m;
}

int plantRhs(double t, const double* y, double* dy, void* user) {
  static_cast<const PlantModel*>(user)->derivative(t, y, dy);
  for (int i = 0; i < kStates; ++i)
    if (!std::isfinite(dy[i])) return -1;
  return 0;
}

}  // namespace

CommandedTrajectory::CommandedTrajectory(const HexapodScenario& s) : p_p_tcp_(s.geometry.p_p_tcp) {
  const Pose T_tcp{Mat3::Identity(), p_p_tcp_};
  T_b_tcp_home_ = s.geometry.T_b_p_home * T_tcp;
  Pose from = T_b_tcp_home_;
  double t = s.rest_before;
  for (const TcpMove& move : s.moves) {
    Segment seg;
    seg.t0 = t;
    seg.T_b_tcp_start = from;
    if (move.kind == MoveKind::Circle) {
      seg.circle = true;
      seg.spec = move.circle;
      seg.t1 = t + move.circle.duration;
      segments_.push_back(seg);
      t = seg.t1 + move.dwell;
      Vec3 v, w;
      from = circlePose(seg, move.circle.duration, &v, &w);
      continue;
    }
    const Pose to{rotationFromRpy(move.rpy), move.position};
    seg.dp = to.p - from.p;
    seg.dphi = logSO3(from.R.transpose() * to.R);
    const double length = seg.dp.norm();
    if (length > 1e-12) {
      seg.profile = Profile(length, move.profile);
      seg.scale = 1.0 / length;
    } else {
      ProfileSpec quintic = move.profile;
      quintic.shape = ProfileShape::Quintic;
      seg.profile = Profile(seg.dphi.norm() > 0.0 ? 1.0 : 0.0, quintic);
      seg.scale = 1.0;
    }
    seg.t1 = t + seg.profile.duration();
    segments_.push_back(seg);
    t = seg.t1 + move.dwell;
    from = to;
  }
  duration_ = t;
}

Pose CommandedTrajectory::circlePose(const Segment& seg, double tau, Vec3* v_b_tcp, Vec3* w_tcp) {
  // Quintic smooth step h(s) = 10 s^3 - 15 s^4 + 6 s^5 on the angular rate: theta' = Omega h,
  // theta = Omega ramp H(s) with H = int h = 2.5 s^4 - 3 s^5 + s^6 (H(1) = 1/2).
  const CircleSpec& c = seg.spec;
  const double omega = c.speed / c.radius;
  const double s = c.ramp > 0.0 ? std::clamp(tau / c.ramp, 0.0, 1.0) : 1.0;
  const double s2 = s * s, s3 = s2 * s;
  const double h = s3 * (10.0 - 15.0 * s + 6.0 * s2);
  const double dh = c.ramp > 0.0 && s < 1.0 ? 30.0 * s2 * (1.0 - s) * (1.0 - s) / c.ramp : 0.0;  // dh/dtau
  const double theta =
      tau < c.ramp ? omega * c.ramp * s2 * s2 * (2.5 - 3.0 * s + s2) : omega * (0.5 * c.ramp + tau - c.ramp);
  const double dtheta = omega * h;
  const Vec3 e1 = Vec3::UnitX(), e2 = Vec3::UnitY();
  Pose T = seg.T_b_tcp_start;
  T.p = seg.T_b_tcp_start.p + c.radius * ((std::cos(theta) - 1.0) * e1 + std::sin(theta) * e2);
  *v_b_tcp = c.radius * dtheta * (-std::sin(theta) * e1 + std::cos(theta) * e2);
  // Tilt phi = A sin(2 pi f tau) h about a fixed axis: body rate phi' axis.
  const double wt = 2.0 * std::numbers::pi * c.tilt_frequency;
  const double phi = c.tilt_amplitude * std::sin(wt * tau) * h;
  const double dphi = c.tilt_amplitude * (wt * std::cos(wt * tau) * h + std::sin(wt * tau) * dh);
  const Vec3 axis = c.tilt_axis.normalized();
  T.R = seg.T_b_tcp_start.R * expSO3(phi * axis);
  *w_tcp = dphi * axis;
  return T;
}

Pose CommandedTrajectory::platformPose(double t, Vec6* xi_dot) const {
  Pose T_b_tcp = T_b_tcp_home_;
  Vec3 v_tcp = Vec3::Zero(), w = Vec3::Zero();
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it) {
    if (t < it->t0) continue;
    if (it->circle) {
      T_b_tcp = circlePose(*it, std::min(t, it->t1) - it->t0, &v_tcp, &w);
      break;
    }
    const ProfileState st = it->profile.at(t - it->t0);
    const double sigma = st.x * it->scale, dsigma = st.v * it->scale;
    T_b_tcp.R = it->T_b_tcp_start.R * expSO3(sigma * it->dphi);
    T_b_tcp.p = it->T_b_tcp_start.p + sigma * it->dp;
    v_tcp = dsigma * it->dp;
    w = dsigma * it->dphi;
    break;
  }
  Pose T_b_p{T_b_tcp.R, T_b_tcp.p - T_b_tcp.R * p_p_tcp_};
  if (xi_dot != nullptr) {
    const Vec3 v_p = v_tcp - T_b_tcp.R * w.cross(p_p_tcp_);
    *xi_dot << T_b_p.R.transpose() * v_p, w;
  }
  return T_b_p;
}

bool CircleSpec::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(radius > 0.0 && speed > 0.0 && duration > 0.0) || !std::isfinite(radius + speed + duration)) {
    return fail("circle radius, speed and duration must be > 0");
  }
  if (!(ramp >= 0.0 && ramp <= duration)) return fail("circle ramp must be within [0, duration] s");
  if (!(tilt_amplitude >= 0.0 && tilt_amplitude < 0.5 && tilt_frequency >= 0.0) ||
      !std::isfinite(tilt_amplitude + tilt_frequency)) {
    return fail("circle tilt amplitude must be within [0, 0.5) rad and its frequency >= 0 Hz");
  }
  if (!tilt_axis.allFinite() || tilt_axis.norm() < 1e-9) return fail("circle tilt axis must be a non-zero vector");
  return true;
}

double HexapodScenario::duration() const { return CommandedTrajectory(*this).duration(); }

bool HexapodScenario::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  std::string reason;
  if (!hexapose::isValid(geometry, &reason)) return fail("geometry: " + reason);
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return fail("sample rate must be > 0 Hz");
  if (!(rest_before >= 0.0)) return fail("rest_before must be >= 0 s");
  for (size_t i = 0; i < moves.size(); ++i) {
    if (moves[i].kind == MoveKind::Circle) {
      if (!moves[i].circle.isValid(&reason)) return fail("move " + std::to_string(i + 1) + ": " + reason);
      if (i + 1 != moves.size() || moves[i].dwell != 0.0) {
        return fail("move " + std::to_string(i + 1) + ": a circle never stops, so it must be the last move, dwell 0");
      }
    }
    if (!moves[i].profile.isValid(&reason)) return fail("move " + std::to_string(i + 1) + ": " + reason);
    if (!(moves[i].dwell >= 0.0)) return fail("move " + std::to_string(i + 1) + ": dwell must be >= 0 s");
    if (!moves[i].position.allFinite() || !moves[i].rpy.allFinite()) {
      return fail("move " + std::to_string(i + 1) + ": non-finite target");
    }
  }
  if (!(platform_mass > 0.0) || !(platform_inertia.array() > 0.0).all()) {
    return fail("platform mass and inertia must be > 0");
  }
  if (!(mode_hz > 0.0 && damping_ratio >= 0.0 && servo_bandwidth_hz > 0.0)) {
    return fail("mode frequency and servo bandwidth must be > 0 Hz, damping ratio >= 0");
  }
  if (!encoder.isValid(&reason)) return fail(reason);
  if (!(sag_mass >= 0.0 && sag_stiffness >= 0.0)) return fail("sag feed-forward mass and stiffness must be >= 0");
  if (!as_built.isValid(&reason)) return fail("as_built: " + reason);
  if (as_built.imu_time_offset > 1.0 / sample_rate_hz) {
    return fail("as_built: the IMU time offset must be within one sample period (" +
                std::to_string(1.0 / sample_rate_hz) + " s)");
  }
  if (!imu.isValid(sample_rate_hz, &reason)) return fail("imu: " + reason);
  if (!(zero_input_duration >= 0.0 && zero_input_rate_hz > 0.0)) {
    return fail("zero-input record needs duration >= 0 s and rate > 0 Hz");
  }
  if (!integrator.isValid(&reason)) return fail(reason);
  if (!initial_perturbation.allFinite()) return fail("initial perturbation must be finite");
  for (const ToolForceLine& line : tool_force) {
    if (!(line.frequency_hz > 0.0) || !(2.0 * line.frequency_hz < sample_rate_hz) || !line.force_b.allFinite()) {
      return fail("tool force: each line needs 0 < frequency_hz < the Nyquist frequency and a finite force_n");
    }
  }
  const CommandedTrajectory trajectory(*this);
  for (double t = 0.0;; t += 0.002) {
    const double tt = std::min(t, trajectory.duration());
    const StrutLengths l = inverseKinematics(geometry, trajectory.platformPose(tt));
    if (const unsigned bad = strokeViolations(geometry, l)) {
      int k = 0;
      while (!(bad & (1u << k))) ++k;
      return fail("the commanded move puts strut " + std::to_string(k + 1) + " at " + std::to_string(l[k]) +
                  " m at t = " + std::to_string(tt) + " s, outside the stroke [" + std::to_string(geometry.strut_min) +
                  ", " + std::to_string(geometry.strut_max) + "] m");
    }
    if (tt >= trajectory.duration()) break;
  }
  return true;
}

bool HexapodAsBuilt::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(platform_mass >= 0.0) || !(platform_inertia.array() >= 0.0).all()) {
    return fail("platform mass and inertia must be >= 0 (0: the nominal)");
  }
  if ((platform_inertia.array() > 0.0).any() && !(platform_inertia.array() > 0.0).all()) {
    return fail("give all three principal moments of inertia or none");
  }
  if (!p_p_cg.allFinite() || p_p_cg.norm() > 0.5) return fail("the CoM must be finite and within 0.5 m of p");
  if (!(stiffness_factor.array() > 0.0).all() || !stiffness_factor.allFinite()) {
    return fail("strut stiffness factors must be > 0");
  }
  if (!(damping_factor.array() >= 0.0).all() || !damping_factor.allFinite()) {
    return fail("strut damping factors must be >= 0");
  }
  if (backlash && (!(backlash->array() >= 0.0).all() || !backlash->allFinite())) {
    return fail("per-strut backlash must be >= 0 m");
  }
  if (!imu_mount_rotation.allFinite() || imu_mount_rotation.norm() > 0.1) {
    return fail("the IMU mount rotation error must be finite and below 0.1 rad");
  }
  if (!imu_lever_arm_error.allFinite() || imu_lever_arm_error.norm() > 0.1) {
    return fail("the IMU lever arm error must be finite and below 0.1 m");
  }
  if (!(imu_time_offset >= 0.0) || !std::isfinite(imu_time_offset)) return fail("the IMU time offset must be >= 0 s");
  if (!backlash_offset.allFinite()) return fail("the initial backlash offsets must be finite");
  return true;
}

HexapodNominal HexapodScenario::nominal() const {
  HexapodNominal n;
  n.platform_mass = platform_mass;
  n.platform_inertia = platform_inertia;
  n.mode_hz = mode_hz;
  n.damping_ratio = damping_ratio;
  const StrutProperties props = strutProperties(*this);
  n.strut_stiffness = props.stiffness;
  n.strut_damping = props.damping;
  n.servo_bandwidth_hz = servo_bandwidth_hz;
  n.encoder_resolution = encoder.resolution;
  n.encoder_backlash = encoder.backlash;
  n.T_p_i = geometry.T_p_i;
  if (gravity_compensation) {
    n.sag_mass = sag_mass > 0.0 ? sag_mass : platform_mass;
    n.sag_stiffness = sag_stiffness > 0.0 ? sag_stiffness : props.stiffness;
  }
  return n;
}

void trueStrutProperties(const HexapodScenario& s, Vec6* stiffness, Vec6* damping) {
  const StrutProperties props = strutProperties(s);
  if (stiffness != nullptr) *stiffness = props.stiffness * s.as_built.stiffness_factor;
  if (damping != nullptr) *damping = props.damping * s.as_built.damping_factor;
}

StrutProperties strutProperties(const HexapodScenario& s) {
  Mat66 J;
  inverseKinematics(s.geometry, s.geometry.T_b_p_home, nullptr, &J);
  const Vec6 m_inv_sqrt = massDiagonal(s).cwiseSqrt().cwiseInverse();
  const Mat66 A = m_inv_sqrt.asDiagonal() * (J.transpose() * J) * m_inv_sqrt.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat66> eig(A);
  const double w = kTwoPi * s.mode_hz;
  StrutProperties p;
  p.stiffness = w * w / eig.eigenvalues()(0);
  p.damping = 2.0 * s.damping_ratio * p.stiffness / w;
  return p;
}

void structuralModes(const HexapodScenario& s, Vec6* frequencies_hz, Mat66* shapes) {
  Mat66 J;
  inverseKinematics(s.geometry, s.geometry.T_b_p_home, nullptr, &J);
  const double k = strutProperties(s).stiffness;
  const Vec6 m_inv_sqrt = massDiagonal(s).cwiseSqrt().cwiseInverse();
  const Mat66 A = m_inv_sqrt.asDiagonal() * (k * J.transpose() * J) * m_inv_sqrt.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Mat66> eig(A);
  if (frequencies_hz != nullptr) *frequencies_hz = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() / kTwoPi;
  if (shapes != nullptr) *shapes = m_inv_sqrt.asDiagonal() * eig.eigenvectors();
}

HexapodRunResult runHexapod(const HexapodScenario& s, uint64_t seed, int run, ServoController* controller) {
  HexapodRunResult r;
  const uint64_t run_seed = runSeed(seed, run);
  PlantModel model(s);
  r.g_b = model.g_b;
  r.time_since_power_on = s.power_on_time + run * s.run_interval;
  const double dt = 1.0 / s.sample_rate_hz;
  const double duration = model.trajectory.duration();
  const size_t n = static_cast<size_t>(std::floor(duration * s.sample_rate_hz + 1e-9)) + 1;
  r.t.reserve(n);
  r.T_b_p.reserve(n);
  r.T_b_tcp.reserve(n);
  r.T_b_p_commanded.reserve(n);
  r.commanded.reserve(n);
  r.lengths.reserve(n);
  r.encoders.reserve(n);
  r.imu.reserve(n);
  r.imu_exact.reserve(n);
  r.imu_bias.reserve(n);
  r.corrections.reserve(n);

  // Initial state: the commanded pose (perturbed for ring-down tests), at rest, motor sides
  // at their commanded lengths plus the gravity feed-forward.
  double y0[kStates];
  StrutLengths l_c, dl_c, sag;
  Pose T_c;
  model.command(0.0, &l_c, &dl_c, &sag, &T_c);
  Pose T_rest = T_c;
  {
    // The true machine (its stiffness, mass and CoM are not what the controller's sag
    // feed-forward assumes) rests where statics puts it: solve J^T F + W = 0 for the pose
    // with the motor sides held at l_c + d (Newton with the elastic stiffness J^T K J).
    // The nominal machine is already there (residual at rounding level): no iteration.
    const StrutLengths l_m = l_c + sag;
    Mat66 J;
    for (int it = 0; it < 50; ++it) {
      const Vec6 residual = model.staticResidual(T_rest, l_m, &J);
      if (residual.norm() <= 1e-9 * (1.0 + model.mass * model.g_b.norm())) break;
      const Mat66 K = J.transpose() * model.k.asDiagonal() * J;
      T_rest = retract(T_rest, Eigen::PartialPivLU<Mat66>(K).solve(residual));
    }
  }
  const Pose T0 = retract(T_rest, s.initial_perturbation);
  const Eigen::Quaterniond q0 = T0.quaternion();
  Eigen::Map<Vec3> p0_out(y0);
  p0_out = T0.p;
  y0[3] = q0.w();
  y0[4] = q0.x();
  y0[5] = q0.y();
  y0[6] = q0.z();
  Eigen::Map<Vec6>(y0 + 7).setZero();
  Eigen::Map<StrutLengths>(y0 + 13) = l_c + sag;

  IntegratorOptions options = s.integrator;
  if (options.max_step <= 0.0) options.max_step = 4.0 * dt;
  detail::CvodeIntegrator cvode(kStates, plantRhs, &model, options);
  if (!cvode.init(0.0, y0)) {
    r.summary = {SimStatus::IntegratorFailed, 0, cvode.error()};
    return r;
  }
  imu::ImuSensor sensor(s.imu, s.sample_rate_hz, run_seed, r.time_since_power_on);
  std::array<Encoder, 6> encoders;
  for (int k = 0; k < 6; ++k) {
    EncoderModel e = s.encoder;
    if (s.as_built.backlash) e.backlash = (*s.as_built.backlash)[k];
    encoders[k] = Encoder(e, s.as_built.backlash_offset[k]);
  }
  const imu::ImuMount mount = trueImuMount(s);
  const double imu_lag = s.as_built.imu_time_offset;
  imu::RigidMotion lagged;  // the motion at t - imu_lag (imu_lag > 0 only)
  const Pose T_p_tcp{Mat3::Identity(), s.geometry.p_p_tcp};
  double dy[kStates];
  model.closed_loop = controller != nullptr;
  StrutLengths pending = StrutLengths::Zero();  // returned at the last cycle, active from this one
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    if (model.closed_loop && t > 0.0 && !cvode.setStopTime(t)) {
      r.summary = {SimStatus::IntegratorFailed, cvode.steps(), cvode.error()};
      return r;
    }
    if (imu_lag > 0.0) {
      // The IMU's instant: CVODE's interpolant (of the method's order) at t - lag inside the
      // previous cycle, whose set-point correction is still the active one. Before t = 0 the
      // machine rests in its initial state.
      const double t_imu = std::max(t - imu_lag, 0.0);
      if (!cvode.advanceOrFail(t_imu, &r.summary)) return r;
      const double* y = cvode.y();
      model.derivative(t_imu, y, dy);
      lagged.R_b_p = PlantModel::poseOf(y).R;
      lagged.a_b_p = Eigen::Map<const Vec3>(dy + 7);
      lagged.w_p = Eigen::Map<const Vec3>(y + 10);
      lagged.dw_p = Eigen::Map<const Vec3>(dy + 10);
    }
    if (!cvode.advanceOrFail(t, &r.summary)) return r;
    const double* y = cvode.y();
    model.correction = pending;  // the IMU sees the acceleration right after t (new set-point)
    model.derivative(t, y, dy);
    if (!cvode.checkFinite(t, dy, &r.summary)) return r;
    const Pose T = PlantModel::poseOf(y);
    model.command(t, &l_c, &dl_c, &sag, &T_c);
    imu::RigidMotion motion;
    motion.R_b_p = T.R;
    motion.a_b_p = Eigen::Map<const Vec3>(dy + 7);
    motion.w_p = Eigen::Map<const Vec3>(y + 10);
    motion.dw_p = Eigen::Map<const Vec3>(dy + 10);
    const imu::ImuSample exact = imu::exactImuSample(t, imu_lag > 0.0 ? lagged : motion, mount, model.g_b);
    StrutLengths enc;
    for (int k = 0; k < 6; ++k) enc[k] = encoders[k].read(y[13 + k]) - sag[k];
    r.t.push_back(t);
    r.T_b_p.push_back(T);
    r.T_b_tcp.push_back(T * T_p_tcp);
    r.T_b_p_commanded.push_back(T_c);
    r.commanded.push_back(model.closed_loop ? StrutLengths(l_c + model.correction) : l_c);
    r.lengths.push_back(inverseKinematics(s.geometry, T));
    r.encoders.push_back(enc);
    r.imu_exact.push_back(exact);
    r.imu.push_back(sensor.sample(exact));
    r.imu_bias.push_back(sensor.lastBias());
    r.corrections.push_back(model.correction);
    if (model.closed_loop) {
      ServoCycle in;
      in.index = i;
      in.t = t;
      in.imu = &r.imu.back();
      in.encoders = &r.encoders.back();
      in.T_b_p_commanded = &r.T_b_p_commanded.back();
      in.commanded_lengths = &l_c;
      in.applied_correction = &r.corrections.back();
      pending.setZero();
      controller->cycle(in, &pending);
      if (!pending.allFinite()) {
        r.summary = {SimStatus::NonFinite, cvode.steps(),
                     "the controller returned a non-finite correction at t = " + std::to_string(t) + " s"};
        return r;
      }
    }
  }
  r.summary = cvode.finished();
  return r;
}

std::vector<imu::ImuSample> simulateHexapodZeroInput(const HexapodScenario& s, uint64_t seed) {
  imu::ImuModel m = s.imu;
  m.accelerometer = detail::asLoggerMeans(m.accelerometer);
  m.gyroscope = detail::asLoggerMeans(m.gyroscope);
  imu::RigidMotion rest;
  rest.R_b_p = s.geometry.T_b_p_home.R;
  const imu::ImuMount mount = trueImuMount(s);
  const imu::ImuSample exact = imu::exactImuSample(0.0, rest, mount, gravityOf(s.geometry));
  imu::ImuSensor sensor(m, s.zero_input_rate_hz, seed, 0.0);
  const size_t n = detail::zeroInputSamples(s.zero_input_duration, s.zero_input_rate_hz);
  std::vector<imu::ImuSample> out;
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    imu::ImuSample e = exact;
    e.t = static_cast<double>(i) / s.zero_input_rate_hz;
    out.push_back(sensor.sample(e));
  }
  return out;
}

}  // namespace hexapose::sim
