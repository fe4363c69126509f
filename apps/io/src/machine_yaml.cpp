#include "hexapose/io/machine_yaml.hpp"

#include <iomanip>
#include <memory>
#include <sstream>
#include <vector>

#include "hexapose/io/errors.hpp"
#include "hexapose/io/yaml.hpp"

namespace hexapose::io {
namespace {

/// Every parameter of the file: its key, its unit (checked on reading: a file in other
/// units must not pass as SI), and where its value and 1-sigma live in the model. Matrices
/// are written row-major (row = sensing axis, column = input axis).
struct Entry {
  const char* key;
  const char* unit;
  int size;
  double* value;
  double* sigma;
};

std::vector<Entry> entries(fusion::MachineModel& m) {
  fusion::MachineModelSigma& s = m.sigma;
  return {
      {"mass_over_stiffness", "s^2", 6, m.flex.mass_over_stiffness.data(), s.mass_over_stiffness.data()},
      {"inertia_over_mass", "m^2", 3, m.flex.inertia_over_mass.data(), s.inertia_over_mass.data()},
      {"p_p_cg", "m", 3, m.flex.p_p_cg.data(), s.p_p_cg.data()},
      {"strut_damping", "s", 6, m.flex.damping_time.data(), s.damping_time.data()},
      {"backlash", "m", 6, m.backlash.data(), s.backlash.data()},
      {"accel_bias", "m/s^2", 3, m.imu.accel_bias.data(), s.accel_bias.data()},
      {"accel_scale_misalignment", "1", 9, m.imu.accel_scale_misalignment.data(), s.accel_scale_misalignment.data()},
      {"gyro_bias", "rad/s", 3, m.imu.gyro_bias.data(), s.gyro_bias.data()},
      {"gyro_scale_misalignment", "1", 9, m.imu.gyro_scale_misalignment.data(), s.gyro_scale_misalignment.data()},
      {"imu_mount_rotation", "rad", 3, m.imu.mount_rotation.data(), s.mount_rotation.data()},
      {"imu_lever_arm", "m", 3, m.imu.lever_arm.data(), s.lever_arm.data()},
      {"time_offset", "s", 1, &m.imu.time_offset, &s.time_offset},
  };
}

/// Eigen stores column-major; the file is row-major for the 3x3 matrices.
int storageIndex(const Entry& e, int file_index) {
  if (e.size != 9) return file_index;
  return (file_index % 3) * 3 + file_index / 3;
}

void writeValues(std::ostringstream& y, const Entry& e, const double* data) {
  if (e.size == 1) {
    y << data[0];
    return;
  }
  y << "[";
  for (int i = 0; i < e.size; ++i) y << (i > 0 ? ", " : "") << data[storageIndex(e, i)];
  y << "]";
}

void readValues(const YamlView& v, const Entry& e, double* data) {
  if (e.size == 1) {
    data[0] = v.asDouble();
    return;
  }
  const std::vector<double> values = v.asDoubles(static_cast<size_t>(e.size));
  for (int i = 0; i < e.size; ++i) data[storageIndex(e, i)] = values[static_cast<size_t>(i)];
}

}  // namespace

void saveMachine(const std::string& path, const fusion::MachineModel& model, const std::string& comment) {
  fusion::MachineModel m = model;
  std::ostringstream y;
  y << std::setprecision(17);
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) y << "# " << line << "\n";
  y << "# hexapose machine file (docs/formats.md): every parameter {value, sigma (1-sigma), unit}, SI;\n"
       "# 3x3 matrices row-major (row = sensing axis, column = input axis).\n";
  y << "format: hexapose-machine-1\n";
  for (const Entry& e : entries(m)) {
    y << e.key << ": {value: ";
    writeValues(y, e, e.value);
    y << ", sigma: ";
    writeValues(y, e, e.sigma);
    y << ", unit: \"" << e.unit << "\"}\n";
  }
  y << "sag_feed_forward: {mass: " << m.sag.mass << ", stiffness: " << m.sag.stiffness
    << "}   # the controller's own [kg], [N/m]\n";
  if (m.encoder_resolution > 0.0) {
    y << "encoder_resolution: {value: " << m.encoder_resolution
      << ", unit: \"m\"}   # the data sheet's, not identified\n";
  }
  writeYamlText(path, y.str(), "machine file");
}

fusion::MachineModel loadMachine(const std::string& path) {
  const YamlView root = YamlView::loadFile(path);
  fusion::MachineModel m;
  const std::vector<Entry> table = entries(m);
  {
    // allowKeys takes an initializer list; check the table's keys by hand with the same tone.
    constexpr const char* kOtherKeys[] = {"format", "sag_feed_forward", "encoder_resolution"};
    std::string list;
    for (const char* key : kOtherKeys) list += std::string(list.empty() ? "" : ", ") + key;
    for (const Entry& e : table) list += std::string(", ") + e.key;
    if (!root.isMap()) root.fail("expected a map of machine parameters");
    for (const auto& item : root.node()) {
      if (!item.first.IsScalar()) {  // a list or map as a key (found by fuzz_yaml_machine)
        YamlView(item.first, std::make_shared<const std::string>(path), "?").fail("expected a text key");
      }
      const std::string key = item.first.as<std::string>();
      bool ok = false;
      for (const char* other : kOtherKeys) ok = ok || key == other;
      for (const Entry& e : table) ok = ok || key == e.key;
      if (!ok)
        YamlView(item.first, std::make_shared<const std::string>(path), key)
            .fail("unknown key (allowed: " + list + ")");
    }
  }
  const std::string format = root["format"].asString();
  if (format != "hexapose-machine-1") root["format"].fail("expected 'hexapose-machine-1', got '" + format + "'");
  for (const Entry& e : table) {
    const YamlView v = root[e.key];
    v.allowKeys({"value", "sigma", "unit"});
    const std::string unit = v["unit"].asString();
    if (unit != e.unit) v["unit"].fail("expected '" + std::string(e.unit) + "' (SI), got '" + unit + "'");
    readValues(v["value"], e, e.value);
    readValues(v["sigma"], e, e.sigma);
    for (int i = 0; i < e.size; ++i) {
      if (e.sigma[i] < 0.0) v["sigma"].fail("a 1-sigma must be >= 0");
    }
  }
  const YamlView sag = root["sag_feed_forward"];
  sag.allowKeys({"mass", "stiffness"});
  m.sag.mass = sag["mass"].asDouble();
  m.sag.stiffness = sag["stiffness"].asDouble();
  if (root.has("encoder_resolution")) {  // optional (files before it have none)
    const YamlView v = root["encoder_resolution"];
    v.allowKeys({"value", "unit"});
    const std::string unit = v["unit"].asString();
    if (unit != "m") v["unit"].fail("expected 'm' (SI), got '" + unit + "'");
    m.encoder_resolution = v["value"].asDouble();
    if (!(m.encoder_resolution > 0.0)) v["value"].fail("the encoder resolution must be > 0 m");
  }
  std::string why;
  if (!m.isValid(&why)) {
    // isValid names the key first ("backlash: must be ..."): point at that key's line.
    const std::string key = why.substr(0, why.find(':'));
    const std::string what = why.substr(why.find(':') == std::string::npos ? 0 : why.find(':') + 2);
    if (root.has(key)) root[key].fail(what);
    root.fail(why);
  }
  m.source = path;
  return m;
}

}  // namespace hexapose::io
