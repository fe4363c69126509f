#include "hexapose/sim/strut_bed.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "cvode_integrator.hpp"
#include "zero_input.hpp"

namespace hexapose::sim {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct BedModel {
  const StrutBedScenario* s = nullptr;
  Profile profile;
  double k = 0.0, c = 0.0, w_servo = 0.0;
  std::vector<double> phase;

  void command(double t, double* x_c, double* v_c, double* a_c) const {
    const ProfileState p = profile.at(t - s->rest_before);
    *x_c = s->start_position + p.x;
    *v_c = p.v;
    if (a_c != nullptr) *a_c = p.a;
  }
  double vibration(double t, double v_c) const {
    if (s->vibration.empty() || profile.peakVelocity() <= 0.0) return 0.0;
    const double envelope = std::abs(v_c) / profile.peakVelocity();
    double a = 0.0;
    for (size_t i = 0; i < s->vibration.size(); ++i) {
      a += s->vibration[i].amplitude * envelope * std::sin(kTwoPi * s->vibration[i].frequency_hz * t + phase[i]);
    }
    return a;
  }
  // y = (x_m, x, v)
  void derivative(double t, const double* y, double* dy) const {
    double x_c, v_c;
    command(t, &x_c, &v_c, nullptr);
    const double dxm = v_c + w_servo * (x_c - y[0]);
    dy[0] = dxm;
    dy[1] = y[2];
    dy[2] = (k * (y[0] - y[1]) + c * (dxm - y[2])) / s->carriage_mass + vibration(t, v_c);
  }
};

int bedRhs(double t, const double* y, double* dy, void* user) {
  static_cast<const BedModel*>(user)->derivative(t, y, dy);
  return std::isfinite(dy[0] + dy[1] + dy[2]) ? 0 : -1;
}

}  // namespace

double StrutBedScenario::duration() const { return rest_before + Profile(distance, profile).duration() + rest_after; }

bool StrutBedScenario::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  std::string reason;
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) return fail("sample rate must be > 0 Hz");
  if (!(rest_before >= 0.0 && rest_after >= 0.0)) return fail("rest times must be >= 0 s");
  if (!(distance >= 0.0) || !std::isfinite(distance)) return fail("move distance must be >= 0 m");
  if (!profile.isValid(&reason)) return fail(reason);
  if (!(stroke_min < stroke_max)) return fail("stroke needs min < max");
  if (start_position < stroke_min || start_position > stroke_max || start_position + distance > stroke_max) {
    return fail("move from " + std::to_string(start_position) + " m by " + std::to_string(distance) +
                " m leaves the stroke [" + std::to_string(stroke_min) + ", " + std::to_string(stroke_max) + "] m");
  }
  if (!(carriage_mass > 0.0 && mode_hz > 0.0 && damping_ratio >= 0.0 && servo_bandwidth_hz > 0.0)) {
    return fail("carriage mass, mode frequency and servo bandwidth must be > 0, damping ratio >= 0");
  }
  for (const auto& v : vibration) {
    if (!(v.frequency_hz > 0.0 && v.amplitude >= 0.0)) return fail("vibration needs frequency > 0 Hz, amplitude >= 0");
  }
  if (!encoder.isValid(&reason)) return fail(reason);
  if (accelerometer.axes != 1) return fail("the test bed's accelerometer has one axis");
  if (!accelerometer.isValid(sample_rate_hz, &reason)) return fail("accelerometer: " + reason);
  if (!(gravity > 0.0)) return fail("gravity must be > 0 m/s^2");
  if (!(zero_input_duration >= 0.0 && zero_input_rate_hz > 0.0)) {
    return fail("zero-input record needs duration >= 0 s and rate > 0 Hz");
  }
  if (!integrator.isValid(&reason)) return fail(reason);
  return true;
}

StrutRunResult runStrutTestBed(const StrutBedScenario& s, uint64_t seed, int run) {
  StrutRunResult r;
  const uint64_t run_seed = runSeed(seed, run);
  std::mt19937_64 rng(run_seed);
  BedModel model;
  model.s = &s;
  model.profile = Profile(s.distance, s.profile);
  const double w = kTwoPi * s.mode_hz;
  model.k = s.carriage_mass * w * w;
  model.c = 2.0 * s.damping_ratio * s.carriage_mass * w;
  model.w_servo = kTwoPi * s.servo_bandwidth_hz;
  std::uniform_real_distribution<double> phase(0.0, kTwoPi);
  for (size_t i = 0; i < s.vibration.size(); ++i) model.phase.push_back(phase(rng));

  const double dt = 1.0 / s.sample_rate_hz;
  const size_t n = static_cast<size_t>(std::floor(s.duration() * s.sample_rate_hz + 1e-9)) + 1;
  r.time_since_power_on = s.power_on_time + run * s.run_interval;
  for (auto* v : {&r.t, &r.a, &r.v, &r.x, &r.commanded, &r.encoder, &r.accel}) v->reserve(n);
  if (s.accelerometer.voltage.enabled) r.volts.reserve(n);

  IntegratorOptions options = s.integrator;
  if (options.max_step <= 0.0) options.max_step = dt;
  detail::CvodeIntegrator cvode(3, bedRhs, &model, options);
  const double y0[3] = {s.start_position, s.start_position, 0.0};
  if (!cvode.init(0.0, y0)) {
    r.summary = {SimStatus::IntegratorFailed, 0, cvode.error()};
    return r;
  }
  imu::Sensor sensor(s.accelerometer, s.sample_rate_hz, run_seed ^ 0x5eedULL, r.time_since_power_on);
  Encoder encoder(s.encoder);
  double dy[3];
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    if (!cvode.advanceOrFail(t, &r.summary)) return r;
    const double* y = cvode.y();
    model.derivative(t, y, dy);
    if (!cvode.checkFinite(t, dy, &r.summary)) return r;
    double x_c, v_c;
    model.command(t, &x_c, &v_c, nullptr);
    r.t.push_back(t);
    r.a.push_back(dy[2]);
    r.v.push_back(y[2]);
    r.x.push_back(y[1]);
    r.commanded.push_back(x_c);
    r.encoder.push_back(encoder.read(y[0]));
    r.accel.push_back(sensor.sample(t, imu::Vec3(dy[2], 0.0, s.gravity)).x());
    if (s.accelerometer.voltage.enabled) r.volts.push_back(sensor.lastVolts(0));
  }
  r.summary = cvode.finished();
  return r;
}

ZeroInputRecord simulateZeroInput(const imu::SensorModel& model, const imu::Vec3& f_case, double duration,
                                  double rate_hz, uint64_t seed) {
  const imu::SensorModel m = detail::asLoggerMeans(model);
  ZeroInputRecord rec;
  const size_t n = detail::zeroInputSamples(duration, rate_hz);
  rec.t.reserve(n);
  rec.value.reserve(n);
  imu::Sensor sensor(m, rate_hz, seed, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    rec.t.push_back(t);
    rec.value.push_back(sensor.sample(t, f_case));
    if (m.voltage.enabled) rec.volts.push_back(sensor.lastVolts(0));
  }
  return rec;
}

}  // namespace hexapose::sim
