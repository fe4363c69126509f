#include "hexapose/fusion/pipeline.hpp"

#include <cmath>

namespace hexapose::fusion {

PipelineResult runPipeline(const Geometry& geometry, const CorrectorOptions& options, const ExperimentData& data) {
  PipelineResult result;
  const size_t n = data.imu.size();
  if (n < 2 || data.encoders.size() != n || data.T_b_p_commanded.size() != n) {
    result.message = "need at least 2 synchronous samples of imu, encoders and commanded poses";
    return result;
  }
  PoseCorrector corrector(geometry, options);
  if (corrector.reset(data.imu[0], data.encoders[0], data.T_b_p_commanded[0]) != CorrectorStatus::Ok) {
    result.message = "forward kinematics of the first encoder sample did not converge";
    return result;
  }
  // The two references: encoders alone (FK seeded by the previous FK) and IMU alone.
  PoseEkf imu_only(options.ekf);
  Pose T_b_p_encoder;
  forwardKinematics(geometry, data.encoders[0], data.T_b_p_commanded[0], &T_b_p_encoder, options.fk);
  const Pose T_b_i0 = T_b_p_encoder * geometry.T_p_i;
  imu::NavState x0;
  x0.t = data.imu[0].t;
  x0.R_b_i = T_b_i0.R;
  x0.p_b_i = T_b_i0.p;
  imu_only.reset(x0, data.imu[0]);
  const Pose T_i_p = geometry.T_p_i.inverse();

  result.samples.resize(n - 1);
  for (size_t k = 1; k < n; ++k) {
    PipelineSample& s = result.samples[k - 1];
    s.status = corrector.step(data.imu[k], data.encoders[k], data.T_b_p_commanded[k], &s.output);
    ++result.status_counts[static_cast<int>(s.status)];
    Pose next;
    const FkSummary fk = forwardKinematics(geometry, data.encoders[k], T_b_p_encoder, &next, options.fk);
    if (fk.converged()) T_b_p_encoder = next;
    s.T_b_p_encoder_only = T_b_p_encoder;
    s.encoder_only_iterations = fk.iterations;
    imu_only.propagate(data.imu[k], corrector.gravity());
    s.T_b_p_imu_only = Pose{imu_only.state().R_b_i, imu_only.state().p_b_i} * T_i_p;
  }
  return result;
}

namespace {

struct Accumulator {
  double sum_p2 = 0.0, max_p = 0.0, sum_r2 = 0.0, max_r = 0.0, iterations = 0.0;
  size_t n = 0;
  void add(const Geometry& g, const Pose& estimate, const Pose& truth) {
    const double ep = (estimate.act(g.p_p_tcp) - truth.act(g.p_p_tcp)).norm();
    const double er = logSO3(truth.R.transpose() * estimate.R).norm();
    sum_p2 += ep * ep;
    sum_r2 += er * er;
    max_p = std::max(max_p, std::isfinite(ep) ? ep : INFINITY);
    max_r = std::max(max_r, std::isfinite(er) ? er : INFINITY);
    ++n;
  }
  ErrorRow row(const std::string& name, double mean_iterations) const {
    ErrorRow r;
    r.estimate = name;
    r.position_rms = std::sqrt(sum_p2 / static_cast<double>(n));
    r.position_max = max_p;
    r.rotation_rms = std::sqrt(sum_r2 / static_cast<double>(n));
    r.rotation_max = max_r;
    r.mean_fk_iterations = mean_iterations;
    return r;
  }
};

}  // namespace

std::vector<ErrorRow> errorTable(const Geometry& geometry, const PipelineResult& result,
                                 std::span<const Pose> T_b_p_truth, std::span<const Pose> T_b_p_commanded) {
  Accumulator commanded, encoder, imu_only, fused;
  double encoder_iterations = 0.0, fused_iterations = 0.0;
  for (size_t k = 0; k < result.samples.size(); ++k) {
    const Pose& truth = T_b_p_truth[k + 1];
    const PipelineSample& s = result.samples[k];
    commanded.add(geometry, T_b_p_commanded[k + 1], truth);
    encoder.add(geometry, s.T_b_p_encoder_only, truth);
    imu_only.add(geometry, s.T_b_p_imu_only, truth);
    fused.add(geometry, s.output.T_b_p_fused, truth);
    encoder_iterations += s.encoder_only_iterations;
    fused_iterations += s.output.fk.iterations;
  }
  const double n = static_cast<double>(std::max<size_t>(1, result.samples.size()));
  return {commanded.row("commanded (no measurement)", -1.0),
          encoder.row("encoder FK alone (seed: previous FK)", encoder_iterations / n),
          imu_only.row("IMU strapdown alone", -1.0),
          fused.row("hexapose: IMU-seeded FK + EKF fusion", fused_iterations / n)};
}

}  // namespace hexapose::fusion

namespace hexapose::fusion {
namespace {

struct TriadNoise {
  double white = 0.0, walk = 0.0, bias = 0.0;
};

TriadNoise triadNoise(const imu::SensorModel& m, double rate_hz) {
  TriadNoise n;
  for (int k = 0; k < m.axes; ++k) {
    const imu::AxisErrors& a = m.axis[static_cast<size_t>(k)];
    const double q_white = m.quantisation / std::sqrt(12.0 * rate_hz);
    n.white = std::max(n.white, std::hypot(a.white_density, q_white));
    const double gm_walk = a.correlation_time > 0.0 ? a.bias_instability * std::sqrt(2.0 / a.correlation_time) : 0.0;
    n.walk = std::max(n.walk, std::hypot(a.random_walk, gm_walk));
    n.bias = std::max(n.bias, std::abs(a.bias) + a.bias_instability);
  }
  return n;
}

}  // namespace

EkfOptions ekfOptionsFromImuModel(const imu::ImuModel& model, double rate_hz) {
  EkfOptions o;
  const TriadNoise a = triadNoise(model.accelerometer, rate_hz);
  const TriadNoise g = triadNoise(model.gyroscope, rate_hz);
  // floors keep the filter from trusting an ideal (all-off) sensor infinitely
  o.accel_noise_density = std::max(a.white, 1e-6);
  o.gyro_noise_density = std::max(g.white, 1e-8);
  o.accel_bias_random_walk = std::max(a.walk, 1e-7);
  o.gyro_bias_random_walk = std::max(g.walk, 1e-9);
  o.initial_accel_bias_sigma = std::max(2.0 * a.bias, 1e-4);
  o.initial_gyro_bias_sigma = std::max(2.0 * g.bias, 1e-6);
  return o;
}

double imuGroupDelay(const imu::ImuModel& model, double rate_hz) {
  return imu::bandLimitGroupDelay(model.accelerometer, rate_hz);
}

}  // namespace hexapose::fusion
