#include "hexapose/fusion/pipeline.hpp"

#include <cmath>
#include <cstdio>

#include "hexapose/fusion/zero_phase.hpp"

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

double rmsNorm(const std::vector<double> (&c)[3]) {
  double sum = 0.0;
  for (size_t k = 0; k < c[0].size(); ++k) sum += c[0][k] * c[0][k] + c[1][k] * c[1][k] + c[2][k] * c[2][k];
  return std::sqrt(sum / static_cast<double>(std::max<size_t>(1, c[0].size())));
}

double hp20Rms(const std::vector<double> (&c)[3], double rate_hz) {
  if (!(rate_hz > 40.0) || c[0].size() < 2) return NAN;
  std::vector<double> hp[3];
  for (int a = 0; a < 3; ++a) hp[a] = zeroPhaseHighPass(c[a], rate_hz, 20.0);
  return rmsNorm(hp);
}

}  // namespace

ErrorRow errorRow(const Geometry& geometry, const std::string& id, const std::string& label,
                  std::span<const Pose> T_b_p_estimate, std::span<const Pose> T_b_p_truth, double rate_hz) {
  std::vector<double> ep[3], er[3];
  ErrorRow row;
  row.id = id;
  row.estimate = label;
  const size_t n = std::min(T_b_p_estimate.size(), T_b_p_truth.size());
  for (int a = 0; a < 3; ++a) {
    ep[a].reserve(n);
    er[a].reserve(n);
  }
  for (size_t k = 0; k < n; ++k) {
    const Pose& estimate = T_b_p_estimate[k];
    const Pose& truth = T_b_p_truth[k];
    const Vec3 dp = estimate.act(geometry.p_p_tcp) - truth.act(geometry.p_p_tcp);
    const Vec3 dr = logSO3(truth.R.transpose() * estimate.R);
    for (int a = 0; a < 3; ++a) {
      ep[a].push_back(dp[a]);
      er[a].push_back(dr[a]);
    }
    const double np = dp.norm(), nr = dr.norm();
    row.position_max = std::max(row.position_max, std::isfinite(np) ? np : INFINITY);
    row.rotation_max = std::max(row.rotation_max, std::isfinite(nr) ? nr : INFINITY);
  }
  row.position_rms = rmsNorm(ep);
  row.rotation_rms = rmsNorm(er);
  row.position_hp20_rms = hp20Rms(ep, rate_hz);
  row.rotation_hp20_rms = hp20Rms(er, rate_hz);
  return row;
}

std::vector<ErrorRow> errorTable(const Geometry& geometry, const PipelineResult& result,
                                 std::span<const Pose> T_b_p_truth, std::span<const Pose> T_b_p_commanded,
                                 double rate_hz) {
  const size_t n = result.samples.size();
  std::vector<Pose> commanded, encoder, imu_only, fused;
  commanded.reserve(n);
  encoder.reserve(n);
  imu_only.reserve(n);
  fused.reserve(n);
  double encoder_iterations = 0.0, fused_iterations = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const PipelineSample& s = result.samples[k];
    commanded.push_back(T_b_p_commanded[k + 1]);
    encoder.push_back(s.T_b_p_encoder_only);
    imu_only.push_back(s.T_b_p_imu_only);
    fused.push_back(s.output.T_b_p_fused);
    encoder_iterations += s.encoder_only_iterations;
    fused_iterations += s.output.fk.iterations;
  }
  const std::span<const Pose> truth = T_b_p_truth.subspan(1, n);
  const double nd = static_cast<double>(std::max<size_t>(1, n));
  std::vector<ErrorRow> table;
  table.push_back(errorRow(geometry, "commanded", "commanded (no measurement)", commanded, truth, rate_hz));
  table.push_back(errorRow(geometry, "encoder_fk", "encoder FK alone (seed: previous FK)", encoder, truth, rate_hz));
  table.back().mean_fk_iterations = encoder_iterations / nd;
  table.push_back(errorRow(geometry, "imu_strapdown", "IMU strapdown alone", imu_only, truth, rate_hz));
  table.push_back(errorRow(geometry, "fused", "hexapose fused (per-strut EKF)", fused, truth, rate_hz));
  table.back().mean_fk_iterations = fused_iterations / nd;
  return table;
}

std::vector<std::string> estimateSummaryLines(const PipelineResult& result, const std::string& machine_source) {
  std::vector<std::string> lines;
  char text[512];
  int fused = 0;
  for (const PipelineSample& s : result.samples) fused += s.output.fused_published ? 1 : 0;
  std::snprintf(text, sizeof text, "machine model: %s; integrity: fused pose published in %d of %zu cycles",
                machine_source.c_str(), fused, result.samples.size());
  lines.emplace_back(text);
  std::string statuses = "statuses:";
  for (int s = 0; s < kCorrectorStatusCount; ++s) {
    if (result.status_counts[s] > 0) {
      statuses +=
          std::string(" ") + toString(static_cast<CorrectorStatus>(s)) + " " + std::to_string(result.status_counts[s]);
    }
  }
  lines.push_back(statuses);
  if (!result.samples.empty()) {
    const CorrectorOutput& last = result.samples.back().output;
    std::snprintf(text, sizeof text,
                  "final backlash offsets [um]: %.3f %.3f %.3f %.3f %.3f %.3f; compliance scales 1 + c_k: %.4f %.4f "
                  "%.4f %.4f %.4f %.4f",
                  last.backlash[0] * 1e6, last.backlash[1] * 1e6, last.backlash[2] * 1e6, last.backlash[3] * 1e6,
                  last.backlash[4] * 1e6, last.backlash[5] * 1e6, last.compliance_scale[0], last.compliance_scale[1],
                  last.compliance_scale[2], last.compliance_scale[3], last.compliance_scale[4],
                  last.compliance_scale[5]);
    lines.emplace_back(text);
  }
  return lines;
}

std::string errorTableJson(const std::vector<ErrorRow>& table) {
  auto number = [](double v) {
    if (!std::isfinite(v)) return std::string("null");
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", v);
    return std::string(text);
  };
  std::string json = "[\n";
  for (size_t i = 0; i < table.size(); ++i) {
    const ErrorRow& r = table[i];
    json += "  {\"row\": \"" + r.id + "\", \"pos_rms_m\": " + number(r.position_rms) +
            ", \"pos_max_m\": " + number(r.position_max) + ", \"rot_rms_rad\": " + number(r.rotation_rms) +
            ", \"rot_max_rad\": " + number(r.rotation_max) + ", \"pos_hp20_rms_m\": " + number(r.position_hp20_rms) +
            ", \"rot_hp20_rms_rad\": " + number(r.rotation_hp20_rms) + "}";
    json += i + 1 < table.size() ? ",\n" : "\n";
  }
  return json + "]\n";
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
