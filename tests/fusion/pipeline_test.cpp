// The whole pipeline on the simulated hexapod-100mm experiment (imu/sim plant, strut
// compliance the encoders cannot see).
#include "hexapose/fusion/pipeline.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose {
namespace {

const std::string kConfig = std::string(HEXAPOSE_SOURCE_DIR) + "/config";

struct Table {
  std::vector<fusion::ErrorRow> rows;
  fusion::PipelineResult result;
};

Table runWith(const std::string& sensor_file, bool compliance = false) {
  sim::HexapodScenario scenario = *io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml").hexapod;
  if (!sensor_file.empty()) scenario.imu = io::loadSensor(kConfig + "/sensors/" + sensor_file).imu;
  const sim::HexapodRunResult run = sim::runHexapod(scenario, 2003, 0);
  EXPECT_TRUE(run.summary.ok()) << run.summary.message;
  fusion::CorrectorOptions options;
  options.ekf = fusion::ekfOptionsFromImuModel(scenario.imu, scenario.sample_rate_hz);
  if (compliance) {
    options.compliance = {scenario.platform_mass, sim::strutProperties(scenario).stiffness};
    options.imu_delay = fusion::imuGroupDelay(scenario.imu, scenario.sample_rate_hz);
  }
  Table table;
  table.result = fusion::runPipeline(scenario.geometry, options, {run.imu, run.encoders, run.T_b_p_commanded});
  EXPECT_TRUE(table.result.ok()) << table.result.message;
  table.rows = fusion::errorTable(scenario.geometry, table.result, run.T_b_p, run.T_b_p_commanded);
  return table;
}

TEST(Pipeline, NavigationGradeImuSeesTheStrutFlexTheEncodersMiss) {
  const Table t = runWith("navigation-grade.yaml");
  ASSERT_EQ(t.rows.size(), 4u);
  const fusion::ErrorRow& encoder = t.rows[1];
  const fusion::ErrorRow& fused = t.rows[3];
  EXPECT_EQ(t.result.status_counts[0], static_cast<int>(t.result.samples.size()));
  EXPECT_GT(encoder.position_max, 30e-6);  // the flex is really there
  EXPECT_LT(fused.position_rms, 0.9 * encoder.position_rms);
  EXPECT_LT(fused.position_max, 0.75 * encoder.position_max);
  EXPECT_LT(fused.rotation_rms, 0.6 * encoder.rotation_rms);
  // the IMU-only row drifts: fusion is what makes the IMU usable
  EXPECT_GT(t.rows[2].position_rms, 10.0 * fused.position_rms);
}

TEST(Pipeline, MemsImuRunsCleanlyAndStaysNearTheEncoders) {
  const Table t = runWith("");
  const fusion::ErrorRow& encoder = t.rows[1];
  const fusion::ErrorRow& fused = t.rows[3];
  EXPECT_EQ(t.result.status_counts[0], static_cast<int>(t.result.samples.size()));
  // a MEMS IMU's noise over the 0.1-0.3 s of a deceleration is as large as the quasi-static
  // flex, so fusion cannot beat the encoders by much there; it must not make things worse
  EXPECT_LT(fused.position_rms, 1.25 * encoder.position_rms);
  EXPECT_LT(fused.position_max, encoder.position_max);
  EXPECT_LE(fused.mean_fk_iterations, 2.05);
}

TEST(Pipeline, StrutComplianceModelRemovesMostOfTheFlexWithAMemsImu) {
  // The IMU measures the acceleration that flexes the struts; with the platform mass and
  // strut stiffness known, the encoders are corrected before the FK.
  const Table t = runWith("", true);
  const fusion::ErrorRow& encoder = t.rows[1];
  const fusion::ErrorRow& fused = t.rows[3];
  EXPECT_EQ(t.result.status_counts[0], static_cast<int>(t.result.samples.size()));
  EXPECT_LT(fused.position_rms, 0.7 * encoder.position_rms);
  EXPECT_LT(fused.position_max, 0.35 * encoder.position_max);
  // the backlash (static, about 7 um after the move) stays: no inertial sensor sees it
  EXPECT_GT(fused.position_rms, 3e-6);
}

TEST(Pipeline, StrutComplianceModelWithANavigationGradeImu) {
  const Table t = runWith("navigation-grade.yaml", true);
  EXPECT_LT(t.rows[3].position_rms, 0.6 * t.rows[1].position_rms);
  EXPECT_LT(t.rows[3].position_max, 0.25 * t.rows[1].position_max);
}

TEST(Pipeline, GroupDelayIsTheSensorModelsLag) {
  // A ramp through the sensor's band limit comes out late by exactly the DC group delay.
  const double rate = 1000.0;
  for (const double f_c : {50.0, 200.0, 400.0}) {
    imu::ImuModel model;
    model.accelerometer.band_limit_hz = f_c;
    imu::Sensor sensor(model.accelerometer, rate, 1);
    double lag = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const double t = k / rate;
      const Vec3 y = sensor.sample(t, Vec3(t, 0.0, 0.0));
      lag = t - y.x();
    }
    EXPECT_NEAR(fusion::imuGroupDelay(model, rate), lag, 1e-9) << f_c;
  }
  imu::ImuModel ideal;
  EXPECT_EQ(fusion::imuGroupDelay(ideal, rate), 0.0);
  imu::ImuModel nyquist;
  nyquist.accelerometer.band_limit_hz = 500.0;
  EXPECT_NEAR(fusion::imuGroupDelay(nyquist, rate), 0.0, 1e-9);
  imu::ImuModel slow;
  slow.accelerometer.band_limit_hz = 5.0;  // f_c << rate: the analog sqrt(2) / (2 pi f_c)
  EXPECT_NEAR(fusion::imuGroupDelay(slow, rate), std::sqrt(2.0) / (2.0 * std::numbers::pi * 5.0), 4.5e-5);  // 0.1 %
}

TEST(Pipeline, TooFewSamplesAreRefused) {
  const Geometry g = defaultMachineToolGeometry();
  const std::vector<imu::ImuSample> imu(1);
  const std::vector<StrutLengths> l(1);
  const std::vector<Pose> T(1);
  const fusion::PipelineResult r = fusion::runPipeline(g, {}, {imu, l, T});
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("at least 2"), std::string::npos);
}

}  // namespace
}  // namespace hexapose
