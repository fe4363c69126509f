#include "hexapose/io/sensor_yaml.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "hexapose/imu/sensor_tuning.hpp"
#include "hexapose/io/errors.hpp"

namespace hexapose::io {
namespace {

constexpr double kG = 9.80665;  // standard gravity: the unit "g" of sensor data sheets
constexpr double kDeg = std::numbers::pi / 180.0;

struct Unit {
  const char* suffix;  // appended to the base key ("" = SI)
  double factor;       // to SI
};

// Units of each kind of quantity (accelerometer "a", gyroscope "w").
const std::vector<Unit> kAccel = {{"", 1.0}, {"_m_s2", 1.0}, {"_ug", 1e-6 * kG}, {"_mg", 1e-3 * kG}, {"_g", kG}};
const std::vector<Unit> kRate = {{"", 1.0}, {"_rad_s", 1.0}, {"_deg_s", kDeg}, {"_deg_h", kDeg / 3600.0}};
const std::vector<Unit> kAccelDensity = {{"", 1.0}, {"_ug_per_rtHz", 1e-6 * kG}, {"_mg_per_rtHz", 1e-3 * kG}};
const std::vector<Unit> kRateDensity = {{"", 1.0}, {"_deg_s_per_rtHz", kDeg}, {"_deg_h_per_rtHz", kDeg / 3600.0}};
const std::vector<Unit> kAccelWalk = {{"", 1.0}, {"_ug_per_rts", 1e-6 * kG}, {"_mg_per_rts", 1e-3 * kG}};
const std::vector<Unit> kRateWalk = {{"", 1.0}, {"_deg_s_per_rts", kDeg}, {"_deg_h_per_rth", kDeg / 3600.0 / 60.0}};
const std::vector<Unit> kRatio = {{"", 1.0}, {"_ppm", 1e-6}, {"_percent", 1e-2}};
const std::vector<Unit> kAngle = {{"_rad", 1.0}, {"_deg", kDeg}};

class Section {
 public:
  Section(const YamlView& view, int axes) : view_(view), axes_(axes) {}

  /// Values of `base` in one of `units` (one per axis; a scalar applies to every axis).
  std::optional<std::vector<double>> quantity(const std::string& base, const std::vector<Unit>& units, size_t count = 0,
                                              bool non_negative = true) {
    std::optional<std::vector<double>> out;
    std::string found;
    for (const Unit& u : units) {
      const std::string key = base + u.suffix;
      allowed_.insert(key);
      auto v = view_.optional(key);
      if (!v) continue;
      if (out) v->fail("'" + base + "' is given twice (also as '" + found + "')");
      found = key;
      const size_t n = count > 0 ? count : static_cast<size_t>(axes_);
      std::vector<double> values;
      if (v->isSequence()) {
        values = v->asDoubles(n);
      } else {
        values.assign(count > 0 ? count : n, v->asDouble());
      }
      for (double& x : values) {
        if (non_negative && x < 0.0) v->fail("must be >= 0 (a density, instability, range or step is never negative)");
        x *= u.factor;
      }
      out = values;
    }
    return out;
  }
  std::optional<YamlView> sub(const std::string& key) {
    allowed_.insert(key);
    return view_.optional(key);
  }
  void allow(const std::string& key) { allowed_.insert(key); }
  /// Throws naming the first key that no lookup asked for.
  void finish() const {
    for (const auto& item : view_.node()) {
      const std::string key = item.first.as<std::string>();
      if (!allowed_.count(key)) {
        view_[key].fail("unknown key; accepted: " + sensorKeyHelp());
      }
    }
  }
  const YamlView& view() const { return view_; }
  int axes() const { return axes_; }

 private:
  YamlView view_;
  int axes_;
  std::set<std::string> allowed_;
};

imu::SensorModel parseSection(const YamlView& view, int axes, bool gyro) {
  if (!view.isMap()) view.fail("expected a map of error terms");
  Section s(view, axes);
  imu::SensorModel m = imu::idealSensor(axes);
  const auto& unit = gyro ? kRate : kAccel;
  if (auto v = s.quantity("bias", unit, 0, false))
    for (int k = 0; k < axes; ++k) m.axis[k].bias = (*v)[k];
  if (auto v = s.quantity("scale_factor", kRatio, 0, false))
    for (int k = 0; k < axes; ++k) m.scale_misalignment(k, k) = (*v)[k];
  if (axes == 1) {
    if (auto v = s.quantity("cross_axis", kRatio, 2, false)) {
      m.scale_misalignment(0, 1) = (*v)[0];
      m.scale_misalignment(0, 2) = (*v)[1];
    }
  } else if (auto v = s.quantity("cross_axis", kRatio, 6, false)) {
    // [s_xy, s_xz, s_yx, s_yz, s_zx, s_zy]: row = sensing axis, column = input axis.
    m.scale_misalignment(0, 1) = (*v)[0];
    m.scale_misalignment(0, 2) = (*v)[1];
    m.scale_misalignment(1, 0) = (*v)[2];
    m.scale_misalignment(1, 2) = (*v)[3];
    m.scale_misalignment(2, 0) = (*v)[4];
    m.scale_misalignment(2, 1) = (*v)[5];
  }
  if (auto v = s.quantity("mount_misalignment", kAngle, 3, false)) m.mount_rotation = Eigen::Vector3d(v->data());
  if (auto v = s.quantity("noise_density", gyro ? kRateDensity : kAccelDensity))
    for (int k = 0; k < axes; ++k) m.axis[k].white_density = (*v)[k];
  if (gyro) {
    if (auto v = s.quantity("arw", {{"_deg_per_rth", kDeg / 60.0}}))
      for (int k = 0; k < axes; ++k) m.axis[k].white_density = (*v)[k];
  }
  if (auto v = s.quantity("bias_instability", unit))
    for (int k = 0; k < axes; ++k) m.axis[k].bias_instability = (*v)[k];
  if (auto v = s.quantity("correlation_time_s", {{"", 1.0}}))
    for (int k = 0; k < axes; ++k) m.axis[k].correlation_time = (*v)[k];
  if (auto v = s.quantity("random_walk", gyro ? kRateWalk : kAccelWalk))
    for (int k = 0; k < axes; ++k) m.axis[k].random_walk = (*v)[k];
  if (auto v = s.quantity("band_limit_hz", {{"", 1.0}}, 1)) m.band_limit_hz = (*v)[0];
  if (auto v = s.quantity("range", unit, 1)) m.range = (*v)[0];
  if (auto v = s.quantity("quantisation", unit, 1)) m.quantisation = (*v)[0];

  if (auto volt = s.sub("voltage")) {
    volt->allowKeys({"zero_output_v", "sensitivity_v_per_g", "sensitivity_v_per_deg_s", "adc_bits", "adc_range_v"});
    m.voltage.enabled = true;
    m.voltage.zero_output = (*volt)["zero_output_v"].asDouble();
    const char* sens_key = gyro ? "sensitivity_v_per_deg_s" : "sensitivity_v_per_g";
    const double sens = (*volt)[sens_key].asDouble();
    if (sens == 0.0) (*volt)[sens_key].fail("sensitivity must not be 0");
    m.voltage.sensitivity = sens / (gyro ? kDeg : kG);
    if (volt->has("adc_bits")) {
      const long bits = (*volt)["adc_bits"].asInt();
      if (bits < 1 || bits > 32) (*volt)["adc_bits"].fail("expected 1..32 bits");
      m.voltage.adc_bits = static_cast<int>(bits);
      const auto range = (*volt)["adc_range_v"].asDoubles(2);
      if (!(range[1] > range[0])) (*volt)["adc_range_v"].fail("expected [min, max] with max > min (V)");
      m.voltage.adc_min = range[0];
      m.voltage.adc_max = range[1];
    }
  }
  if (auto drift = s.sub("switch_on_drift")) {
    // Equation (2): y(t) = c0 + c1 exp(-t / T). For a voltage sensor c0_v, c1_v are the
    // zero-input output voltage itself; the bias they imply is (y - zero_output) / s.
    Section d(*drift, axes);
    d.allow("time_constant_s");
    const double T = (*drift)["time_constant_s"].asDouble();
    if (!(T > 0.0)) (*drift)["time_constant_s"].fail("must be > 0 s");
    std::vector<double> c0(axes, 0.0), c1(axes, 0.0);
    auto c0_v = d.quantity("c0_v", {{"", 1.0}}, 0, false);
    auto c1_v = d.quantity("c1_v", {{"", 1.0}}, 0, false);
    if (c0_v || c1_v) {
      if (!m.voltage.enabled) drift->fail("c0_v / c1_v need a voltage output (voltage: ...)");
      for (int k = 0; k < axes; ++k) {
        if (c0_v) c0[k] = imu::voltsToSi(m.voltage, (*c0_v)[k]);
        if (c1_v) c1[k] = (*c1_v)[k] / m.voltage.sensitivity;
      }
    }
    if (auto v = d.quantity("c0", unit, 0, false)) c0 = *v;
    if (auto v = d.quantity("c1", unit, 0, false)) c1 = *v;
    d.finish();
    for (int k = 0; k < axes; ++k) {
      m.axis[k].drift_c0 = c0[k];
      m.axis[k].drift_c1 = c1[k];
      m.axis[k].drift_time_constant = T;
    }
  }
  s.finish();
  std::string why;
  // Rate-independent checks here (the scenario checks the rate against the band limit).
  if (!m.isValid(1e12, &why)) view.fail(why);
  return m;
}

}  // namespace

SensorConfig parseSensor(const YamlView& root) {
  root.allowKeys({"name", "kind", "description", "source", "accelerometer", "gyroscope"});
  SensorConfig c;
  c.name = root["name"].asString();
  const std::string kind = root["kind"].asString();
  if (kind == "single-axis-accelerometer") {
    c.six_axis = false;
    if (root.has("gyroscope")) root["gyroscope"].fail("a single-axis accelerometer has no gyroscope section");
    c.accelerometer = parseSection(root["accelerometer"], 1, false);
  } else if (kind == "six-axis-imu") {
    c.six_axis = true;
    c.imu.accelerometer = parseSection(root["accelerometer"], 3, false);
    c.imu.gyroscope = parseSection(root["gyroscope"], 3, true);
  } else {
    root["kind"].fail("expected 'single-axis-accelerometer' or 'six-axis-imu', got '" + kind + "'");
  }
  return c;
}

SensorConfig loadSensor(const std::string& path) { return parseSensor(YamlView::loadFile(path)); }

imu::ImuModel loadSixAxisImu(const std::string& path) {
  const SensorConfig sensor = loadSensor(path);
  if (!sensor.six_axis) throw InputError(path + ": key 'kind': --sensor needs a six-axis-imu");
  return sensor.imu;
}

std::string sensorKeyHelp() {
  return "bias[_m_s2|_ug|_mg|_g|_rad_s|_deg_s|_deg_h], scale_factor[_ppm|_percent], cross_axis[_ppm|_percent], "
         "mount_misalignment_(rad|deg), noise_density[_ug_per_rtHz|_mg_per_rtHz|_deg_s_per_rtHz|_deg_h_per_rtHz], "
         "arw_deg_per_rth, bias_instability[...], correlation_time_s, random_walk[_ug_per_rts|_mg_per_rts|"
         "_deg_s_per_rts|_deg_h_per_rth], switch_on_drift{c0,c1|c0_v,c1_v,time_constant_s}, band_limit_hz, "
         "range[...], quantisation[...], voltage{zero_output_v,sensitivity_v_per_g,adc_bits,adc_range_v}";
}

}  // namespace hexapose::io
