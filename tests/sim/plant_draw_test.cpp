// sim::drawPlant (plant_draw.hpp): each deviation follows its prior, zero priors give the
// nominal plant, a seed gives one plant.
#include <gtest/gtest.h>

#include <cmath>

#include "hexapose/sim/plant_draw.hpp"

namespace hexapose {
namespace {

sim::PlantPriors somePriors() {
  sim::PlantPriors p;
  p.compliance.setConstant(0.3);
  p.inertia.setConstant(0.3);
  p.p_p_cg.setConstant(0.02);
  p.damping_time.setConstant(1.0);
  p.backlash.setConstant(5e-6);
  p.backlash_offset.setConstant(2.5e-6);
  p.imu_mount_rotation.setConstant(5e-3);
  p.imu_lever_arm.setConstant(5e-3);
  p.imu_time_offset_mean = 0.5e-3;
  p.imu_time_offset_sigma = 0.25e-3;
  p.draw_imu = true;
  p.accel_bias.setConstant(4e-2);
  p.gyro_bias.setConstant(2e-3);
  return p;
}

TEST(PlantDraw, ZeroPriorsGiveTheNominalPlant) {
  const sim::HexapodScenario s;
  const sim::HexapodScenario d = sim::drawPlant(s, sim::PlantPriors{}, 7);
  EXPECT_EQ(d.as_built.stiffness_factor, Vec6::Ones());
  EXPECT_EQ(d.as_built.damping_factor, Vec6::Ones());
  EXPECT_EQ(d.as_built.p_p_cg, Vec3::Zero());
  EXPECT_EQ(d.as_built.platform_inertia, s.platform_inertia);
  ASSERT_TRUE(d.as_built.backlash);
  EXPECT_EQ(*d.as_built.backlash, Vec6::Constant(s.encoder.backlash));
  EXPECT_EQ(d.as_built.backlash_offset, Vec6::Zero());
  EXPECT_EQ(d.as_built.imu_time_offset, 0.0);
  EXPECT_EQ(d.imu.accelerometer.axis[0].bias, s.imu.accelerometer.axis[0].bias);  // draw_imu off
}

TEST(PlantDraw, OneSeedOnePlantEveryPlantValid) {
  sim::HexapodScenario s;
  s.encoder.backlash = 5e-6;
  const sim::PlantPriors p = somePriors();
  const sim::HexapodScenario a = sim::drawPlant(s, p, 11), b = sim::drawPlant(s, p, 11), c = sim::drawPlant(s, p, 12);
  EXPECT_EQ(a.as_built.stiffness_factor, b.as_built.stiffness_factor);
  EXPECT_EQ(a.imu.gyroscope.axis[2].bias, b.imu.gyroscope.axis[2].bias);
  EXPECT_NE(a.as_built.stiffness_factor, c.as_built.stiffness_factor);
  std::string why;
  for (uint64_t seed = 1; seed <= 200; ++seed) EXPECT_TRUE(sim::drawPlant(s, p, seed).isValid(&why)) << why;
}

// Sample moments over 4000 draws against the priors: 4000 draws put the sample sigma of a
// normal within about 1.1 % (1 sigma) of the truth, so 5 % is a 4.5-sigma bound.
TEST(PlantDraw, DeviationsFollowTheirPriors) {
  sim::HexapodScenario s;
  s.encoder.backlash = 5e-6;
  const sim::PlantPriors p = somePriors();
  const int n = 4000;
  double compliance2 = 0.0, cg2 = 0.0, mount2 = 0.0, bias2 = 0.0, offset_mean = 0.0, time_mean = 0.0;
  for (int i = 0; i < n; ++i) {
    const sim::HexapodScenario d = sim::drawPlant(s, p, 1000 + i);
    const double c = 1.0 / d.as_built.stiffness_factor[3] - 1.0;  // (m / k_k) / (m / k) - 1
    compliance2 += c * c / n;
    cg2 += d.as_built.p_p_cg[1] * d.as_built.p_p_cg[1] / n;
    mount2 += d.as_built.imu_mount_rotation[2] * d.as_built.imu_mount_rotation[2] / n;
    bias2 += d.imu.accelerometer.axis[0].bias * d.imu.accelerometer.axis[0].bias / n;
    offset_mean += d.as_built.backlash_offset[0] / n;
    time_mean += d.as_built.imu_time_offset / n;
    EXPECT_GE(d.as_built.imu_time_offset, 0.0);
    EXPECT_LE(d.as_built.imu_time_offset, 1.0 / s.sample_rate_hz);
  }
  EXPECT_NEAR(std::sqrt(compliance2), 0.3, 0.05 * 0.3);
  EXPECT_NEAR(std::sqrt(cg2), 0.02, 0.05 * 0.02);
  EXPECT_NEAR(std::sqrt(mount2), 5e-3, 0.05 * 5e-3);
  EXPECT_NEAR(std::sqrt(bias2), 4e-2, 0.05 * 4e-2);
  EXPECT_NEAR(offset_mean, 0.0, 4.5 * 2.5e-6 / std::sqrt(n));
  EXPECT_NEAR(time_mean, 0.5e-3, 4.5 * 0.25e-3 / std::sqrt(n));
}

}  // namespace
}  // namespace hexapose
