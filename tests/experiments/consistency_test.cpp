// Monte-Carlo consistency of the real-time estimator (issue 8): 50 seeds of hexapod-100mm
// (2.5 s: rest, a 100 mm move, rest), each seed's plant drawn from the priors the filter
// states (experiments/consistency.hpp, sim::drawPlant), mean NEES of the 6-D pose and mean NIS
// of each strut against their 95 % chi-square bands of the mean of 50 runs.
//
// What is consistent today, and only that, is asserted (consistency_benchmark measures the
// rest; the figures and causes are in the issue-8 report): with the flex priors (compliance,
// CoM, inertia, damping) zeroed in the machine model and hence in the draw, i.e. a filter
// given an exact flex model,
//   - the MEMS IMU's mean pose NEES is inside its band (its NIS is not: at rest a constant
//     encoder reading enters as white noise, its innovations vanish, rest NIS 0.000);
//   - the navigation-grade IMU's mean NIS of every strut is inside its band (its NEES is not:
//     4.3, below the band, the filter's pose covariance larger than its errors).
// With the flex priors stated (the shipped nominal model) neither holds for the filter's own
// covariance: the compliance prior enters as white noise of the dynamic flex while the true
// compliance error persists, and it scales only the flex beyond the sag feed-forward, so the
// static c * sag pose offset is in no covariance; the CoM prior is in none either. The published
// covariance is the consider analysis's (CorrectorOptions::consider_analysis), which carries
// the compliance prior with its whole sensitivity: its pose NEES is inside (the last test).
#include <gtest/gtest.h>

#include "hexapose/experiments/consistency.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"

namespace hexapose {
namespace {

const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";

sim::HexapodScenario scenarioWith(const std::string& sensor) {
  io::ScenarioConfig config = io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml");
  io::replaceSensor(&config, kConfig + "/sensors/" + sensor);
  return *config.hexapod;
}

/// The options `estimate` uses, the time offset's prior one the plant can realise, and the flex
/// model stated exact (its priors zero: the draw then takes the nominal flex).
fusion::CorrectorOptions exactFlexOptions(const sim::HexapodScenario& scenario) {
  fusion::CorrectorOptions o =
      experiments::consistencyCorrectorOptions(scenario, experiments::ConsistencyPlant::Priors);
  o.machine.sigma.mass_over_stiffness.setZero();
  o.machine.sigma.p_p_cg.setZero();
  o.machine.sigma.inertia_over_mass.setZero();
  o.machine.sigma.damping_time.setZero();
  return o;
}

experiments::ConsistencyFigures monteCarlo(const sim::HexapodScenario& scenario,
                                           const fusion::CorrectorOptions& options, int seeds = 50) {
  experiments::ConsistencyOptions mc;
  mc.plant = experiments::ConsistencyPlant::Priors;
  mc.seeds = seeds;
  experiments::ConsistencyFigures f;
  std::string why;
  EXPECT_TRUE(experiments::checkConsistency(scenario, options, mc, &f, &why)) << why;
  return f;
}

TEST(ConsistencySlow, MemsPoseNeesInsideItsBandWithAnExactFlexModel) {
  const sim::HexapodScenario scenario = scenarioWith("mems-industrial.yaml");
  const experiments::ConsistencyFigures f = monteCarlo(scenario, exactFlexOptions(scenario));
  EXPECT_GE(f.nees, f.nees_lo) << "the filter's pose covariance is larger than its errors";
  EXPECT_LE(f.nees, f.nees_hi) << "the filter's pose covariance is smaller than its errors";
}

TEST(ConsistencySlow, NavigationGradeStrutNisInsideTheirBandsWithAnExactFlexModel) {
  const sim::HexapodScenario scenario = scenarioWith("navigation-grade.yaml");
  const fusion::CorrectorOptions options = exactFlexOptions(scenario);
  ASSERT_TRUE(options.compliance_consider);  // the holding gyro's configuration (adaptToHoldingGyro)
  const experiments::ConsistencyFigures f = monteCarlo(scenario, options);
  for (int k = 0; k < 6; ++k) {
    EXPECT_GE(f.nis[k], f.nis_lo) << "strut " << k + 1;
    EXPECT_LE(f.nis[k], f.nis_hi) << "strut " << k + 1;
  }
}

// With the flex priors stated (the shipped nominal model), the consider analysis
// (CorrectorOptions::consider_analysis) puts the compliance prior into the published covariance
// with its whole sensitivity, the static c * sag included, and the CoM prior through the flex's
// sensitivity to it: on 20 seeds (1-20) the MEMS IMU's mean pose NEES is 5.6 in its band
// 4.6-7.6, the navigation grade's 5.1 (measured; 50 seeds: 5.8 and 5.3 in 5.1-7.0; with the
// compliance alone 6.6 and 5.8). The filter's own covariance (the analysis off) gave 18.0 and
// 11.8 there. 2-3 s for both in Release.
TEST(ConsistencySlow, PoseNeesInsideItsBandWithTheCompliancePriorInTheAnalysis) {
  for (const char* sensor : {"mems-industrial.yaml", "navigation-grade.yaml"}) {
    const sim::HexapodScenario scenario = scenarioWith(sensor);
    const fusion::CorrectorOptions options =
        experiments::consistencyCorrectorOptions(scenario, experiments::ConsistencyPlant::Priors);
    ASSERT_TRUE(options.consider_analysis);                                // the check turns it on
    ASSERT_GT(options.machine.sigma.mass_over_stiffness.minCoeff(), 0.0);  // the compliance prior is stated
    const experiments::ConsistencyFigures f = monteCarlo(scenario, options, 20);
    EXPECT_GE(f.nees, f.nees_lo) << sensor << ": the published pose covariance is larger than the errors";
    EXPECT_LE(f.nees, f.nees_hi) << sensor << ": the published pose covariance is smaller than the errors";
  }
}

// The encoders' quantisation in the analysis (CorrectorOptions::encoder_resolution): at rest a
// reading stands on one count, its quantisation one constant error the pose fits, and the
// analysis predicts the innovations that leaves instead of white resolution^2 / 12 noise. The
// error's correlation follows the reading's own change (a count that stands is one error), and
// the analysis's white noise of the flex carries the lead's (1 + k)^2 + k^2 on the flex's
// sample. 50 priors-drawn plants, MEMS IMU: rest NIS 0.59-0.87 per strut, mean NIS 0.89-1.14,
// every strut inside the band 0.65-1.43 (measured 2026-12-21). Before: with the correlation
// from the filter's predicted readings rest NIS 0.18-0.24 (the IMU noise of a platform settling
// after the move decorrelated a standing count) and strut 4 at 0.642; with the quantisation
// white 0.000; without the lead's noise strut 2 at 1.49, above. The first rest still gives
// 0.000 (the reset FK took those very readings). 3.5 s in Release.
TEST(ConsistencySlow, MemsRestNisFollowsTheQuantisationOfAStandingReading) {
  const sim::HexapodScenario scenario = scenarioWith("mems-industrial.yaml");
  const fusion::CorrectorOptions options =
      experiments::consistencyCorrectorOptions(scenario, experiments::ConsistencyPlant::Priors);
  ASSERT_GT(options.encoder_resolution, 0.0);  // the data sheet's count, the analysis's quantisation
  ASSERT_GT(options.imu_delay, 0.0);           // the band limit's lead, whose noise the analysis carries
  const experiments::ConsistencyFigures f = monteCarlo(scenario, options);
  for (int k = 0; k < 6; ++k) {
    EXPECT_GT(f.nis_rest[k], 0.5) << "strut " << k + 1 << ": the analysis predicts more than a standing reading leaves";
    EXPECT_GE(f.nis[k], f.nis_lo) << "strut " << k + 1;
    EXPECT_LE(f.nis[k], f.nis_hi) << "strut " << k + 1;
  }
}

// The consider analysis only reads the filter: every published pose is bit-identical with it on
// and off (one priors-drawn plant of hexapod-100mm, both IMUs).
TEST(ConsiderAnalysis, LeavesEveryEstimateBitIdentical) {
  for (const char* sensor : {"mems-industrial.yaml", "navigation-grade.yaml"}) {
    const sim::HexapodScenario scenario = scenarioWith(sensor);
    fusion::CorrectorOptions on =
        experiments::consistencyCorrectorOptions(scenario, experiments::ConsistencyPlant::Priors);
    ASSERT_TRUE(on.consider_analysis);
    fusion::CorrectorOptions off = on;
    off.consider_analysis = false;
    const sim::HexapodScenario plant =
        sim::drawPlant(scenario, experiments::statedPlantPriors(on, scenario), /*seed=*/3);
    const sim::HexapodRunResult run = sim::runHexapod(plant, 3, 0);
    ASSERT_TRUE(run.summary.ok()) << run.summary.message;
    fusion::PoseCorrector a(scenario.geometry, on), b(scenario.geometry, off);
    ASSERT_EQ(a.reset(run.imu[0], run.encoders[0], run.T_b_p_commanded[0]), fusion::CorrectorStatus::Ok);
    ASSERT_EQ(b.reset(run.imu[0], run.encoders[0], run.T_b_p_commanded[0]), fusion::CorrectorStatus::Ok);
    int stationary = 0;
    for (size_t k = 1; k < run.imu.size(); ++k) {
      fusion::CorrectorOutput oa, ob;
      ASSERT_EQ(a.step(run.imu[k], run.encoders[k], run.T_b_p_commanded[k], &oa),
                b.step(run.imu[k], run.encoders[k], run.T_b_p_commanded[k], &ob));
      stationary += oa.stationary ? 1 : 0;
      ASSERT_TRUE(oa.T_b_p_fused.p == ob.T_b_p_fused.p && oa.T_b_p_fused.R == ob.T_b_p_fused.R)
          << sensor << " cycle " << k;
      ASSERT_TRUE(oa.strut_corrections == ob.strut_corrections) << sensor << " cycle " << k;
      ASSERT_TRUE(a.ekf().x().nav.p_b_i == b.ekf().x().nav.p_b_i) << sensor << " cycle " << k;
    }
    EXPECT_GT(stationary, 0);  // both the rest hold and the motion were run
    EXPECT_LT(stationary, static_cast<int>(run.imu.size()) - 1);
  }
}

}  // namespace
}  // namespace hexapose
