#include "hexapose/commission/simulated.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "hexapose/core/ensure.hpp"

namespace hexapose::commission {
namespace {

double largestAbs(const imu::SensorModel& m, double imu::AxisErrors::*field) {
  double v = 0.0;
  for (int k = 0; k < 3; ++k) v = std::max(v, std::abs(m.axis[k].*field));
  return v;
}

Vec3 deterministicBias(const imu::SensorModel& m, double t_on) {
  Vec3 b;
  for (int k = 0; k < 3; ++k) {
    const imu::AxisErrors& a = m.axis[k];
    b[k] = a.bias + a.drift_c0 +
           (a.drift_time_constant > 0.0 ? a.drift_c1 * std::exp(-t_on / a.drift_time_constant) : 0.0);
  }
  return b;
}

/// Per-sample white-noise sigma, as sensor_model.hpp defines the density N: y_k += N sqrt(f_s) n
/// after the band limit (the Allan convention, sigma(tau) = N / sqrt(tau)), so the samples carry
/// N sqrt(f_s) whatever the band limit; with the quantisation. (The density over the band
/// limit's noise bandwidth pi/2 f_c, as this was before, understated it 1.8 times at 1 kHz and
/// 200 Hz: the IMU weighed 3 times too much and its parameters' sigmas were too small.)
Vec3 sampleSigma(const imu::SensorModel& m, double rate_hz) {
  Vec3 s;
  for (int k = 0; k < 3; ++k) {
    const double white = m.axis[k].white_density * std::sqrt(rate_hz);
    const double q = m.quantisation / std::sqrt(12.0);
    s[k] = std::max(std::sqrt(white * white + q * q), 1e-12);
  }
  return s;
}

}  // namespace

CommissioningRecord recordFromRun(const sim::HexapodRunResult& run, const Geometry& geometry) {
  return {.sources = {},
          .geometry = geometry,
          .g_b = run.g_b,
          .t = run.t,
          .encoders = run.encoders,
          .commanded = run.commanded,
          .imu = run.imu};
}

fusion::MachineModel priorFromNominal(const sim::HexapodNominal& n, const imu::ImuModel& sensor) {
  fusion::MachineModel m = fusion::nominalMachineModel(n.platform_mass, n.platform_inertia, n.strut_stiffness,
                                                       n.strut_damping, n.encoder_backlash, n.T_p_i.p);
  m.sag = {n.sag_mass, n.sag_stiffness};
  m.encoder_resolution = n.encoder_resolution;
  if (!(n.encoder_backlash > 0.0)) m.sigma.backlash.setConstant(1e-5);  // no data sheet value: 10 um
  const imu::SensorModel& a = sensor.accelerometer;
  const imu::SensorModel& g = sensor.gyroscope;
  // 1-sigma floors: a sensor file that states no bias still has one.
  m.sigma.accel_bias.setConstant(std::max(largestAbs(a, &imu::AxisErrors::bias) +
                                              largestAbs(a, &imu::AxisErrors::drift_c0) +
                                              largestAbs(a, &imu::AxisErrors::drift_c1),
                                          1e-3));
  m.sigma.gyro_bias.setConstant(std::max(largestAbs(g, &imu::AxisErrors::bias) +
                                             largestAbs(g, &imu::AxisErrors::drift_c0) +
                                             largestAbs(g, &imu::AxisErrors::drift_c1),
                                         1e-4));
  for (auto [S, model] :
       {std::pair{&m.sigma.accel_scale_misalignment, &a}, std::pair{&m.sigma.gyro_scale_misalignment, &g}}) {
    const Mat3& file = model->scale_misalignment;
    const double scale = std::max(file.diagonal().cwiseAbs().maxCoeff(), 1e-3);
    double cross = 0.0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (r != c) cross = std::max(cross, std::abs(file(r, c)));
    cross = std::max(cross, 5e-4);
    *S = Mat3::Constant(cross);
    S->diagonal().setConstant(scale);
  }
  return m;
}

IdentifyOptions optionsFor(const imu::ImuModel& sensor, double rate_hz, double encoder_resolution) {
  IdentifyOptions o;
  o.accel_sigma = sampleSigma(sensor.accelerometer, rate_hz);
  o.gyro_sigma = sampleSigma(sensor.gyroscope, rate_hz);
  o.filter_delay = imu::bandLimitGroupDelay(sensor.accelerometer, rate_hz);
  if (sensor.accelerometer.band_limit_hz > 0.0) {
    // The band limit's impulse response as the sensor applies it (zero input first: the
    // sensor starts its filter in steady state), until it has decayed.
    imu::SensorModel band = imu::idealSensor(3);
    band.band_limit_hz = sensor.accelerometer.band_limit_hz;
    imu::Sensor filter(band, rate_hz, 0);
    filter.sample(0.0, Vec3::Zero());
    double sum = 0.0;
    for (int m = 0; m < 64; ++m) {
      const double h = filter.sample((m + 1) / rate_hz, m == 0 ? Vec3(Vec3::UnitX()) : Vec3(Vec3::Zero())).x();
      o.imu_filter.push_back(h);
      sum += h;
      if (m > 4 && std::abs(h) < 1e-7) break;
    }
    for (double& h : o.imu_filter) h /= sum;
  }
  o.encoder_sigma = std::max(encoder_resolution, 1e-9) / std::sqrt(12.0);
  o.encoder_resolution = encoder_resolution;  // the sigmas with the quantisation's correlation
  o.load_angular_acceleration = o.gyro_sigma.maxCoeff() / o.knot_spacing < kLoadPhiDdMaxNoise;
  return o;
}

fusion::MachineModel trueMachineModel(const sim::HexapodScenario& s, double time_since_power_on) {
  const sim::HexapodNominal n = s.nominal();
  const sim::HexapodAsBuilt& ab = s.as_built;
  fusion::MachineModel m = priorFromNominal(n, s.imu);
  const double mass = ab.platform_mass > 0.0 ? ab.platform_mass : n.platform_mass;
  const Vec3 inertia = (ab.platform_inertia.array() > 0.0).all() ? ab.platform_inertia : n.platform_inertia;
  for (int k = 0; k < 6; ++k) {
    const double k_k = n.strut_stiffness * ab.stiffness_factor[k];
    m.flex.mass_over_stiffness[k] = mass / k_k;
    m.flex.damping_time[k] = n.strut_damping * ab.damping_factor[k] / k_k;
  }
  m.flex.inertia_over_mass = inertia / mass;
  m.flex.p_p_cg = ab.p_p_cg;
  m.backlash = ab.backlash ? *ab.backlash : Vec6::Constant(s.encoder.backlash);
  // Sensor chain: x_s = Exp(mount_s)^T Exp(as_built)^T x_nominal, y = (I + S) x_s + b: to
  // first order S - [as_built + mount_s]x per sensor.
  fusion::ImuCalibration c;
  c.accel_bias = deterministicBias(s.imu.accelerometer, time_since_power_on);
  c.gyro_bias = deterministicBias(s.imu.gyroscope, time_since_power_on);
  c.mount_rotation = ab.imu_mount_rotation + s.imu.accelerometer.mount_rotation;
  c.accel_scale_misalignment = s.imu.accelerometer.scale_misalignment;
  c.gyro_scale_misalignment =
      s.imu.gyroscope.scale_misalignment - hat(s.imu.gyroscope.mount_rotation - s.imu.accelerometer.mount_rotation);
  c.lever_arm = n.T_p_i.p + ab.imu_lever_arm_error;
  c.time_offset = ab.imu_time_offset;
  m.imu = toIdentifiedGauge(c);
  m.source = "truth";
  return m;
}

RecordBias recordMeanBias(const sim::HexapodRunResult& run, int imu_decimation) {
  HEXAPOSE_ENSURE(imu_decimation >= 1, "recordMeanBias: imu_decimation must be >= 1");
  RecordBias mean;
  size_t count = 0;
  for (size_t i = 0; i < run.imu_bias.size(); i += static_cast<size_t>(imu_decimation), ++count) {
    mean.accel += run.imu_bias[i].f_i;
    mean.gyro += run.imu_bias[i].w_i;
  }
  if (count > 0) {
    mean.accel /= static_cast<double>(count);
    mean.gyro /= static_cast<double>(count);
  }
  return mean;
}

fusion::MachineModel trueMachineModel(const sim::HexapodScenario& s, const RecordBias& bias) {
  fusion::MachineModel m = trueMachineModel(s, 0.0);
  // toIdentifiedGauge moves only the rotation between S_a, S_g and theta: the biases are in
  // the fit's gauge as they are.
  m.imu.accel_bias = bias.accel;
  m.imu.gyro_bias = bias.gyro;
  return m;
}

fusion::MachineModel truthReference(const fusion::MachineModel& truth, const fusion::MachineModel& identified) {
  fusion::MachineModel m = identified;
  m.flex = truth.flex;
  m.backlash = truth.backlash;
  m.imu = truth.imu;
  m.source = "truth";
  return m;
}

bool simulateCommissioning(const sim::HexapodScenario& s, uint64_t seed, bool exact_imu, CommissioningSetup* out,
                           std::string* why) {
  const sim::HexapodRunResult run = sim::runHexapod(s, seed, 0);
  if (!run.summary.ok()) {
    if (why != nullptr) *why = "the simulation failed: " + run.summary.message;
    return false;
  }
  CommissioningSetup& u = *out;
  u.description = "scenario " + s.name + " (simulated), seed " + std::to_string(seed);
  u.rate_hz = s.sample_rate_hz;
  u.record = recordFromRun(run, s.geometry);
  const sim::HexapodNominal nominal = s.nominal();
  u.prior = priorFromNominal(nominal, s.imu);
  u.options = optionsFor(s.imu, s.sample_rate_hz, nominal.encoder_resolution);
  // What the fit's constant biases estimate: the sensor's bias over the IMU samples it uses,
  // its in-run Gauss-Markov and random-walk states included (docs/commissioning.md).
  u.truth = trueMachineModel(s, recordMeanBias(run, u.options.imu_decimation));
  if (exact_imu) {
    u.record.imu = run.imu_exact;
    sim::HexapodScenario ideal = s;
    ideal.imu = imu::ImuModel{};
    u.truth = trueMachineModel(ideal, run.time_since_power_on);
    u.options.filter_delay = 0.0;
    u.options.imu_filter.clear();
    u.options.accel_sigma.setConstant(1e-3);
    u.options.gyro_sigma.setConstant(1e-5);
    u.options.load_angular_acceleration = true;  // no gyro noise to differentiate (IdentifyOptions)
  }
  return true;
}

}  // namespace hexapose::commission
