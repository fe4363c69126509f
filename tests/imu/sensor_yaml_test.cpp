// The shipped sensor files load, their units convert as the keys say, and bad ones fail
// with one message naming the key.
#include "hexapose/io/sensor_yaml.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "hexapose/io/errors.hpp"

using namespace hexapose;

namespace {
const std::string kSensors = HEXAPOSE_SOURCE_DIR "/config/sensors/";
constexpr double kG = 9.80665;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string errorOf(const std::string& text) {
  try {
    io::parseSensor(io::YamlView::loadString(text, "test.yaml"));
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SensorYaml, KistlerFromTable1AndEquation2) {
  const io::SensorConfig c = io::loadSensor(kSensors + "kistler-8304b2.yaml");
  ASSERT_FALSE(c.six_axis);
  const imu::SensorModel& m = c.accelerometer;
  EXPECT_NEAR(m.range, 2.0 * kG, 1e-12);
  EXPECT_DOUBLE_EQ(m.band_limit_hz, 300.0);
  EXPECT_TRUE(m.voltage.enabled);
  EXPECT_NEAR(m.voltage.sensitivity, 1.0 / kG, 1e-15);
  EXPECT_EQ(m.voltage.adc_bits, 16);
  EXPECT_NEAR(m.axis[0].white_density, 8.1e-6 * kG, 1e-15);
  // The zero-input output voltage is eq. (2) itself.
  EXPECT_NEAR(m.voltage.zero_output + m.voltage.sensitivity * m.axis[0].drift_c0, 2.37575, 1e-12);
  EXPECT_NEAR(m.voltage.sensitivity * m.axis[0].drift_c1, 0.00978, 1e-12);
  EXPECT_DOUBLE_EQ(m.axis[0].drift_time_constant, 25418.26);
  EXPECT_NEAR(m.scale_misalignment(0, 2), 0.005, 1e-15);
  EXPECT_TRUE(m.isValid(1000.0, nullptr));
  EXPECT_FALSE(m.isValid(500.0, nullptr));  // below twice the 300 Hz band limit
}

TEST(SensorYaml, SixAxisUnitsConvert) {
  const io::SensorConfig mems = io::loadSensor(kSensors + "mems-industrial.yaml");
  ASSERT_TRUE(mems.six_axis);
  EXPECT_NEAR(mems.imu.accelerometer.axis[1].bias, -1.5e-3 * kG, 1e-15);
  EXPECT_NEAR(mems.imu.gyroscope.axis[0].white_density, 0.15 * kDeg / 60.0, 1e-15);  // deg/sqrt(h)
  EXPECT_NEAR(mems.imu.gyroscope.axis[2].random_walk, 2.0 * kDeg / 3600.0 / 60.0, 1e-18);
  EXPECT_NEAR(mems.imu.gyroscope.axis[0].bias_instability, 3.0 * kDeg / 3600.0, 1e-15);
  EXPECT_NEAR(mems.imu.accelerometer.scale_misalignment(0, 0), 1000e-6, 1e-15);
  EXPECT_NEAR(mems.imu.accelerometer.scale_misalignment(2, 1), 0.03e-2, 1e-15);
  EXPECT_TRUE(mems.imu.isValid(1000.0, nullptr));
  const io::SensorConfig nav = io::loadSensor(kSensors + "navigation-grade.yaml");
  EXPECT_TRUE(nav.imu.isValid(1000.0, nullptr));
  EXPECT_LT(nav.imu.gyroscope.axis[0].white_density, mems.imu.gyroscope.axis[0].white_density / 10.0);
}

TEST(SensorYaml, BadFilesNameTheKey) {
  const std::string head = "name: x\nkind: six-axis-imu\naccelerometer:\n  range_g: 8\n";
  EXPECT_NE(errorOf(head + "  nosie_density_ug_per_rtHz: 3\ngyroscope: {}\n")
                .find("test.yaml:5: key 'accelerometer.nosie_density_ug_per_rtHz': unknown key"),
            std::string::npos)
      << errorOf(head + "  nosie_density_ug_per_rtHz: 3\ngyroscope: {}\n");
  EXPECT_NE(errorOf(head + "  noise_density_ug_per_rtHz: -3\ngyroscope: {}\n")
                .find("key 'accelerometer.noise_density_ug_per_rtHz': must be >= 0"),
            std::string::npos);
  EXPECT_NE(errorOf(head + "  bias_mg: 1\n  bias_ug: 2\ngyroscope: {}\n").find("given twice"), std::string::npos);
  EXPECT_NE(errorOf(head + "  bias_instability_ug: 5\ngyroscope: {}\n").find("correlation time"), std::string::npos);
  EXPECT_NE(errorOf(head).find("missing required key 'gyroscope'"), std::string::npos) << errorOf(head);
  EXPECT_NE(errorOf("name: x\nkind: laser\n").find("key 'kind'"), std::string::npos);
  EXPECT_NE(errorOf("name: x\nkind: single-axis-accelerometer\naccelerometer: {bias_mg: [1, 2]}\n").find("bias_mg"),
            std::string::npos);
}
