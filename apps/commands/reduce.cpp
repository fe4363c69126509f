// hexapose reduce: one single-axis accelerometer record -> 1-D motion t, a, v, x through the
// paper's error-reduction chain (FIR, bias-model removal, cumulative integration, velocity
// reconstruction) or hexapose's smoother (with the encoder when given).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "cli_checks.hpp"
#include "cli_lists.hpp"
#include "hexapose/imu/reconstruct.hpp"
#include "hexapose/imu/sensor_tuning.hpp"
#include "hexapose/io/accel_csv.hpp"
#include "hexapose/io/bias_yaml.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

struct ReduceCliOptions {
  std::string accel, sensor, bias_model, encoder, out;
  std::string filter = "fir", integrator = "trapezoid", reconstruct = "linear", window;
  double cutoff = 100.0, transition = 40.0, attenuation = 60.0;
  double time_since_power_on = 0.0;
  double encoder_sigma = 35e-6, strut_mode_hz = 0.0;
};

int runReduce(const ReduceCliOptions& o) {
  std::optional<io::SensorConfig> sensor;
  if (!o.sensor.empty()) {
    sensor = io::loadSensor(o.sensor);
    if (sensor->six_axis) io::throwAt(o.sensor, 0, "reduce needs a single-axis accelerometer, not a six-axis IMU");
  }
  imu::ReduceOptions ro;
  if (o.filter == "fir") {
    ro.filter = true;
  } else if (o.filter == "none") {
    ro.filter = false;
  } else {
    throw io::InputError("--filter: expected none or fir, got '" + o.filter + "'");
  }
  ro.fir.cutoff_hz = o.cutoff;
  ro.fir.transition_hz = o.transition;
  ro.fir.stopband_attenuation_db = o.attenuation;
  ro.rule = parseFlag<imu::IntegrationRule>("--integrator", o.integrator);
  ro.method = parseFlag<imu::ReconstructionMethod>("--reconstruct", o.reconstruct);
  if (o.window == "auto") {
    ro.detect_window = true;
  } else if (!o.window.empty()) {
    const auto w = parseNumberPair(o.window);
    if (!w || !(w->second > w->first))
      throw io::InputError("--window: expected T0,T1 [s] with T0 < T1, or auto; got '" + o.window + "'");
    ro.window_t0 = w->first;
    ro.window_t1 = w->second;
    ro.window_given = true;
  }
  const imu::SensorModel* sm = sensor ? &sensor->accelerometer : nullptr;
  io::AccelRecord rec = io::readAccelCsv(o.accel, sm, 3);
  // The record's clock: t + time_since_power_on is the time since power-on (the bias model's clock).
  if (!o.bias_model.empty()) {
    const io::BiasFile bias = io::loadBiasYaml(o.bias_model);
    ro.remove_bias_model = true;
    ro.bias_model = bias.model;
    ro.bias_model.t0 -= o.time_since_power_on;
    if (bias.unit == io::BiasUnit::Volts) {
      if (sm == nullptr || !sm->voltage.enabled)
        io::throwAt(o.bias_model, 0, "unit V needs --sensor with a voltage output to convert to m/s^2");
      ro.bias_model = imu::biasModelToSi(ro.bias_model, sm->voltage);
    }
  }
  if (sm != nullptr && rec.t.size() > 1) {
    // The smoother's noise model and the sensor's band-limit lag (at the record's mean rate).
    const double rate_hz = static_cast<double>(rec.t.size() - 1) / (rec.t.back() - rec.t.front());
    imu::tuneReduceFromSensor(*sm, rate_hz, &ro);
  }
  std::vector<double> encoder;
  if (!o.encoder.empty()) {
    std::vector<double> te, xe;
    io::readPositionCsv(o.encoder, &te, &xe);
    encoder.resize(rec.t.size());
    const imu::SeriesCheck c = imu::resampleLinear(te, xe, rec.t, encoder);
    if (!c.ok()) io::throwAt(o.encoder, 0, std::string("cannot resample the encoder: ") + imu::toString(c.status));
    if (!std::isfinite(encoder.front()))
      io::throwAt(o.encoder, 0, "the encoder record must cover the first accelerometer sample (its origin)");
    const double origin = encoder.front();
    for (double& x : encoder) x -= origin;  // on x's origin: x(t_0) = 0
    ro.smoother.estimate_scale_factor = true;
    ro.smoother.initial_position_sigma = 1e-3;
    ro.smoother.encoder_sigma = o.encoder_sigma;
    ro.smoother.encoder_compliance_hz = o.strut_mode_hz;
  }
  std::string why;
  if (!ro.isValid(&why)) throw io::InputError(why);
  const imu::ReduceResult r = imu::reduceMotion({rec.t, rec.a, encoder}, ro);
  if (!r.ok()) {
    const long line = r.index < rec.lines.size() ? rec.lines[r.index] : 0;
    switch (r.status) {
      case imu::SeriesStatus::NoRestBefore:
      case imu::SeriesStatus::NoRestAfter:
      case imu::SeriesStatus::NoMove:
      case imu::SeriesStatus::TooShort:
      case imu::SeriesStatus::OutsideRecord:
      case imu::SeriesStatus::NonFinite:
      case imu::SeriesStatus::NonMonotonicTime:
        io::throwAt(o.accel, line, r.message);
      default:
        std::fprintf(stderr, "hexapose reduce: %s: %s\n", o.accel.c_str(), r.message.c_str());
        return 1;
    }
  }
  std::string chain = std::string("filter ") + (ro.filter ? "fir (" + std::to_string(r.fir_taps) + " taps)" : "none") +
                      ", bias model " + (ro.remove_bias_model ? o.bias_model : "none") + ", integrator " +
                      imu::toString(ro.rule) + ", reconstruct " + imu::toString(ro.method);
  if (ro.method != imu::ReconstructionMethod::None)
    chain += ", window [" + std::to_string(rec.t[r.window_begin]) + ", " + std::to_string(rec.t[r.window_end]) + "] s";
  io::writeMotionCsv(o.out, rec.t, r.a, r.v, r.x,
                     {"hexapose reduce " + o.accel + ": " + chain, "SI units: s, m/s^2, m/s, m"});
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<ReduceCliOptions>();
  sub.add_option("--accel", o->accel, "accelerometer CSV: t,a (s, m/s^2) or t,volts (s, V; needs --sensor)")
      ->required();
  sub.add_option("--sensor", o->sensor, "sensor YAML (volts conversion, the smoother's noise model)");
  // The numbers are checked here, so that a bad one is named by its flag (the FIR's and the
  // smoother's checks name their fields: "fir: transition_hz must be > 0"), and a flag whose
  // input is not given (--bias-model, --encoder) is refused instead of silently ignored.
  CLI::Option* bias_model =
      sub.add_option("--bias-model", o->bias_model, "bias.yaml from `hexapose bias-fit` (eq. 2), removed from a");
  sub.add_option("--time-since-power-on", o->time_since_power_on,
                 "time since sensor power-on at t = 0 of --accel [s] (the bias model's clock)")
      ->capture_default_str()
      ->check(finiteNumber("a time [s]"))  // finite only: a clock whose t = 0 precedes power-on may be meant
      ->needs(bias_model);
  sub.add_option("--filter", o->filter, "low-pass before integration: none | fir (zero-phase Kaiser)")
      ->capture_default_str();
  CLI::Option* cutoff = sub.add_option("--cutoff", o->cutoff, "FIR cut-off, centre of the transition band [Hz]")
                            ->capture_default_str()
                            ->check(finiteBound(0.0, true, "a frequency [Hz]"));
  CLI::Option* transition = sub.add_option("--transition", o->transition, "FIR transition width [Hz]")
                                ->capture_default_str()
                                ->check(finiteBound(0.0, true, "a width [Hz]"));
  CLI::Option* attenuation =
      sub.add_option("--attenuation", o->attenuation, "FIR stopband attenuation [dB]")
          ->capture_default_str()
          ->check(finiteRange(0.0, true, 200.0, "an attenuation [dB]"));  // FirDesignOptions::isValid: (0, 200)
  sub.add_option("--integrator", o->integrator, enumHelp<imu::IntegrationRule>())->capture_default_str();
  sub.add_option("--reconstruct", o->reconstruct, enumHelp<imu::ReconstructionMethod>())->capture_default_str();
  sub.add_option("--window", o->window,
                 "move window T0,T1 [s], or 'auto' (detected from rest before and after); default: the whole record, "
                 "which must start and end at rest");
  CLI::Option* encoder =
      sub.add_option("--encoder", o->encoder, "encoder displacement CSV t,x (s, m) for quadratic or the smoother");
  CLI::Option* encoder_sigma =
      sub.add_option("--encoder-sigma", o->encoder_sigma, "encoder 1-sigma for the smoother [m]")
          ->capture_default_str()
          ->check(finiteBound(0.0, true, "a length sigma [m]"))
          ->needs(encoder);
  CLI::Option* strut_mode =
      sub.add_option(
             "--strut-mode-hz", o->strut_mode_hz,
             "axial mode of the strut between encoder and accelerometer [Hz] (the encoder sees x + a/(2 pi f)^2); "
             "0 = rigid")
          ->capture_default_str()
          ->check(finiteBound(0.0, false, "a frequency [Hz]"))  // 0: rigid
          ->needs(encoder);
  sub.add_option("--out", o->out, "motion CSV t,a,v,x (s, m/s^2, m/s, m); '-' is stdout")->required();
  return [=] {
    // A flag the chosen chain does not use is refused, not silently ignored (a bad --filter or
    // --reconstruct name is left to runReduce, which names it).
    refuseUnused({cutoff, transition, attenuation}, o->filter != "none",
                 "not used with --filter none (it sets the FIR)");
    const auto method = parseEnum<imu::ReconstructionMethod>(o->reconstruct);
    refuseUnused({encoder_sigma, strut_mode}, !method || *method == imu::ReconstructionMethod::Smoother,
                 "only the smoother uses it (--reconstruct smoother)");
    return runReduce(*o);
  };
}

const bool registered = registerSubcommand(
    {"reduce", "Accelerometer record -> t,a,v,x through the paper's error reduction (or the smoother)", setup});

}  // namespace
}  // namespace hexapose::apps
