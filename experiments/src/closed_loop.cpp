#include "hexapose/experiments/closed_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "hexapose/core/option_checks.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/imu/gravity.hpp"

namespace hexapose::experiments {
namespace {

ClosedLoopResult failed(ClosedLoopResult r, ClosedLoopStatus status, const std::string& message) {
  r.status = status;
  r.message = message;
  return r;
}

/// The scenario as drawn: the nominal machine without the as-built deviations. Only what
/// follows from it (and the scenario's nominal()) may reach the controller.
sim::HexapodScenario nominalScenario(const sim::HexapodScenario& s) {
  sim::HexapodScenario n = s;
  n.as_built = sim::HexapodAsBuilt{};
  return n;
}

Vec3 gravityOf(const Geometry& g) {
  return imu::gravityInBase(g.site.latitude_rad, g.site.height_m, g.R_level_b, g.site.gravity);
}

/// The servo controller: PoseCorrector on the cycle's samples, CorrectionLaw on its error.
class HexaposeController final : public sim::ServoController {
 public:
  HexaposeController(const Geometry& geometry, const fusion::CorrectorOptions& corrector_options,
                     const fusion::MachineModel& machine, const Vec3& g_b, const fusion::CorrectionLawOptions& law,
                     bool apply, size_t n, ClosedLoopResult* result)
      : geometry_(geometry),
        corrector_(geometry, corrector_options),
        law_(geometry, machine, g_b, law),
        apply_(apply),
        result_(result) {
    result_->corrections.reserve(n);
    result_->T_b_p_fused.reserve(n);
    T_p_i_ = geometry.T_p_i;
  }

  double complianceTolerance() const { return law_.complianceTolerance(); }
  bool started() const { return started_; }
  bool startFailed() const { return start_failed_; }

  void cycle(const sim::ServoCycle& in, StrutLengths* correction) noexcept override {
    correction->setZero();
    if (!started_) {
      const fusion::CorrectorStatus s = corrector_.reset(*in.imu, *in.encoders, *in.T_b_p_commanded);
      start_failed_ = s != fusion::CorrectorStatus::Ok;
      law_.reset(*in.T_b_p_commanded);
      started_ = true;
      last_T_c_ = *in.T_b_p_commanded;
      record(*in.T_b_p_commanded, *correction);
      return;
    }
    const fusion::CorrectorStatus cs = corrector_.step(*in.imu, *in.encoders, *in.T_b_p_commanded, &out_);
    ++result_->corrector_status_counts[cs];
    fusion::CorrectionInput law_in;
    law_in.T_b_p_commanded = *in.T_b_p_commanded;
    // The integral uses the fused error only from a cycle whose fused pose is the filter's.
    law_in.estimate_valid = cs == fusion::CorrectorStatus::Ok || cs == fusion::CorrectorStatus::CorrectionClamped ||
                            cs == fusion::CorrectorStatus::StrutSkipped;
    law_in.xi_error = out_.xi_error;
    law_in.xi_error_rate = errorRate(in);
    const fusion::CorrectionStatus ls = law_.step(law_in, &law_out_);
    ++result_->law_status_counts[ls];
    if (apply_ && ls != fusion::CorrectionStatus::NonFinite && ls != fusion::CorrectionStatus::NotInitialised) {
      *correction = law_out_.correction;
    }
    last_T_c_ = *in.T_b_p_commanded;
    record(out_.T_b_p_fused, *correction);
  }

 private:
  /// Pose-error rate for the damping term: the EKF's IMU velocity and the gyro against the
  /// commanded twist (backward difference of the commanded poses), in right-perturbation
  /// coordinates of the commanded pose (small-error approximation).
  Vec6 errorRate(const sim::ServoCycle& in) const {
    const double T = law_.options().sample_period;
    const imu::NavState& x = corrector_.ekf().state();
    const Mat3 R_b_p = x.R_b_i * T_p_i_.R.transpose();
    const Vec3 w_p = T_p_i_.R * in.imu->w_i;
    const Vec3 v_b_p = x.v_b_i - R_b_p * w_p.cross(T_p_i_.p);
    const Vec3 v_c = (in.T_b_p_commanded->p - last_T_c_.p) / T;
    const Vec3 w_c = logSO3(last_T_c_.R.transpose() * in.T_b_p_commanded->R) / T;
    Vec6 rate;
    rate << in.T_b_p_commanded->R.transpose() * (v_b_p - v_c), w_p - w_c;
    return rate.allFinite() ? rate : Vec6::Zero();
  }

  void record(const Pose& T_fused, const StrutLengths& correction) {
    // Capacity reserved for every cycle: no allocation in the loop.
    if (result_->corrections.size() < result_->corrections.capacity()) {
      result_->corrections.push_back(correction);
      result_->T_b_p_fused.push_back(T_fused);
    }
  }

  Geometry geometry_;
  fusion::PoseCorrector corrector_;
  fusion::CorrectionLaw law_;
  bool apply_;
  ClosedLoopResult* result_;
  Pose T_p_i_;
  Pose last_T_c_;
  fusion::CorrectorOutput out_;
  fusion::CorrectionOutput law_out_;
  bool started_ = false;
  bool start_failed_ = false;
};

}  // namespace

bool ClosedLoopOptions::isValid(std::string* why) const {
  return HEXAPOSE_OPTION_NESTED(law) && (!machine || checkNested(why, "machine", machine->isValid(why))) &&
         HEXAPOSE_OPTION_NON_NEGATIVE(strut_length_sigma) && HEXAPOSE_OPTION_FINITE(min_gain_margin_db) &&
         HEXAPOSE_OPTION_FINITE(min_phase_margin_deg);
}

fusion::LoopPlant nominalLoopPlant(const sim::HexapodScenario& scenario) {
  const sim::HexapodScenario n = nominalScenario(scenario);
  fusion::LoopPlant p;
  p.sample_period = 1.0 / n.sample_rate_hz;
  p.servo_bandwidth_hz = n.servo_bandwidth_hz;
  Vec6 f;
  sim::structuralModes(n, &f, nullptr);
  p.mode_hz = f;
  // The plant's strut damping c = 2 zeta k / w_1 gives mode i the ratio zeta w_i / w_1.
  p.damping_ratio = n.damping_ratio * f / f[0];
  return p;
}

TcpErrorRow tcpErrorRow(const std::string& name, const std::vector<Pose>& T_b_p_truth,
                        const std::vector<Pose>& T_b_p_commanded, const Vec3& p_p_tcp, double T) {
  TcpErrorRow row;
  row.name = name;
  const size_t n = std::min(T_b_p_truth.size(), T_b_p_commanded.size());
  if (n == 0) return row;
  double pos2 = 0.0, rot2 = 0.0, contour2 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3 x = T_b_p_truth[i].act(p_p_tcp);
    const Vec3 c = T_b_p_commanded[i].act(p_p_tcp);
    const Vec3 e = x - c;
    const double rot = logSO3(T_b_p_commanded[i].R.transpose() * T_b_p_truth[i].R).norm();
    pos2 += e.squaredNorm();
    rot2 += rot * rot;
    row.pos_max_m = std::max(row.pos_max_m, e.norm());
    row.rot_max_rad = std::max(row.rot_max_rad, rot);
    if (i == 0 || i + 1 == n) continue;
    const Vec3 c_prev = T_b_p_commanded[i - 1].act(p_p_tcp);
    const Vec3 c_next = T_b_p_commanded[i + 1].act(p_p_tcp);
    const Vec3 d1 = (c_next - c_prev) / (2.0 * T);
    const Vec3 d2 = (c_next - 2.0 * c + c_prev) / (T * T);
    const double speed = d1.norm();
    if (speed < 1e-3) continue;
    const Vec3 t = d1 / speed;
    const Vec3 b = d1.cross(d2);
    double normal = 0.0;
    if (b.norm() < 1e-9 * speed * speed * speed) {
      normal = (e - e.dot(t) * t).norm();
    } else {
      normal = std::abs(e.dot(b.normalized().cross(t)));
    }
    contour2 += normal * normal;
    ++row.contour_samples;
  }
  row.pos_rms_m = std::sqrt(pos2 / static_cast<double>(n));
  row.rot_rms_rad = std::sqrt(rot2 / static_cast<double>(n));
  row.contour_rms_m = row.contour_samples > 0 ? std::sqrt(contour2 / row.contour_samples) : 0.0;
  return row;
}

ClosedLoopResult runClosedLoop(const sim::HexapodScenario& scenario, uint64_t seed, const ClosedLoopOptions& options) {
  ClosedLoopResult r;
  std::string why;
  if (!options.isValid(&why))
    return failed(std::move(r), ClosedLoopStatus::InvalidInput, "closed-loop options: " + why);
  // The controller's machine model: a machine file's, or the drawing's.
  const sim::HexapodNominal drawing = scenario.nominal();
  if (options.machine) {
    r.machine = *options.machine;
  } else {
    if (!(drawing.platform_mass > 0.0) || !(drawing.platform_inertia.array() > 0.0).all() ||
        !(drawing.strut_stiffness > 0.0)) {
      return failed(std::move(r), ClosedLoopStatus::NoPlatformModel,
                    "scenario '" + scenario.name +
                        "' has no platform model (mass, inertia and strut stiffness > 0) for the correction law's "
                        "feed-forward: give its 'platform:' block or pass a machine file (--machine)");
    }
    r.machine = fusion::nominalMachineModel(drawing.platform_mass, drawing.platform_inertia, drawing.strut_stiffness,
                                            drawing.strut_damping, drawing.encoder_backlash, drawing.T_p_i.p);
    r.machine.sag = {drawing.sag_mass, drawing.sag_stiffness};
  }
  if (!r.machine.flex.enabled()) {
    return failed(std::move(r), ClosedLoopStatus::NoPlatformModel,
                  "machine model '" + r.machine.source + "' has no strut compliance (mass_over_stiffness all 0)");
  }
  if (!scenario.isValid(&why)) return failed(std::move(r), ClosedLoopStatus::InvalidInput, "scenario: " + why);
  const sim::HexapodScenario nominal = nominalScenario(scenario);
  const Geometry& geometry = nominal.geometry;

  fusion::CorrectionLawOptions law = options.law;
  law.sample_period = 1.0 / nominal.sample_rate_hz;
  law.servo_bandwidth_hz = nominal.servo_bandwidth_hz;
  if (!checkLoop(nominalLoopPlant(scenario), law, options.min_gain_margin_db, options.min_phase_margin_deg, &r.margins,
                 &why)) {
    return failed(std::move(r), ClosedLoopStatus::MarginsRefused, "the correction loop is refused: " + why);
  }

  fusion::CorrectorOptions corrector = fusion::sensorCorrectorOptions(nominal.imu, nominal.sample_rate_hz);
  corrector.machine = r.machine;
  corrector.strut_length_sigma = options.strut_length_sigma > 0.0
                                     ? options.strut_length_sigma
                                     : std::max(drawing.encoder_resolution / std::sqrt(12.0), 1e-7);
  if (!corrector.isValid(&why)) {
    return failed(std::move(r), ClosedLoopStatus::InvalidInput, "pose corrector options: " + why);
  }

  const double duration = scenario.duration();
  if (options.run_open_loop) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    r.open_loop = sim::runHexapod(scenario, seed, 0);
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.open_loop_speed = duration / std::max(wall, 1e-9);
    r.open_loop_speed_cpu = duration / std::max(cpu, 1e-9);
    if (!r.open_loop.summary.ok()) {
      return failed(std::move(r), ClosedLoopStatus::SimulationFailed,
                    "open-loop simulation failed: " + r.open_loop.summary.message);
    }
  }
  const size_t n = static_cast<size_t>(std::floor(duration * scenario.sample_rate_hz + 1e-9)) + 1;
  HexaposeController controller(geometry, corrector, r.machine, gravityOf(geometry), law, options.apply_corrections, n,
                                &r);
  r.compliance_tolerance = controller.complianceTolerance();
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  r.closed_loop = sim::runHexapod(scenario, seed, 0, &controller);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.closed_loop_speed = duration / std::max(wall, 1e-9);
  r.closed_loop_speed_cpu = duration / std::max(cpu, 1e-9);
  if (controller.startFailed()) {
    return failed(std::move(r), ClosedLoopStatus::EstimatorFailed,
                  "the pose corrector could not start: forward kinematics of the first encoder lengths failed");
  }
  if (!r.closed_loop.summary.ok()) {
    return failed(std::move(r), ClosedLoopStatus::SimulationFailed,
                  "closed-loop simulation failed: " + r.closed_loop.summary.message);
  }
  const double T = 1.0 / scenario.sample_rate_hz;
  if (options.run_open_loop) {
    r.table.push_back(
        tcpErrorRow("tcp_uncorrected", r.open_loop.T_b_p, r.open_loop.T_b_p_commanded, geometry.p_p_tcp, T));
  }
  r.table.push_back(
      tcpErrorRow("tcp_corrected", r.closed_loop.T_b_p, r.closed_loop.T_b_p_commanded, geometry.p_p_tcp, T));
  return r;
}

}  // namespace hexapose::experiments
