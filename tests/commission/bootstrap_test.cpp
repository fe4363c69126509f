// The parametric-bootstrap bias correction (commission/bootstrap.hpp): its plant is the
// identified machine and nothing of the scenario's truth, and on a record with a known bias
// mechanism the corrected estimate is nearer the truth than the fit's.
#include "hexapose/commission/bootstrap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "hexapose/commission/simulated.hpp"
#include "hexapose/io/scenario_yaml.hpp"

using namespace hexapose;

namespace {

const std::string kShort = HEXAPOSE_SOURCE_DIR "/tests/commission/data/commission-short.yaml";

commission::BootstrapOptions bootstrapOptions(int replicas, int iterations = 1, uint64_t seed = 0) {
  commission::BootstrapOptions o;
  o.replicas = replicas;
  o.iterations = iterations;
  o.seed = seed;
  return o;
}

sim::HexapodScenario shortScenario() {
  const io::ScenarioConfig config = io::loadScenario(kShort);
  EXPECT_TRUE(config.hexapod.has_value());
  return *config.hexapod;
}

}  // namespace

// The plant built from a model is that model: trueMachineModel (scenario -> MachineModel) of
// bootstrapScenario(scenario, m) gives back every value of m, with every parameter of m moved
// off the nominal and off the scenario's as-built truth (so a parameter the plant dropped or
// took from the scenario would come back as the nominal's or the truth's).
TEST(BootstrapPlant, MapsBackToTheModelItWasBuiltFrom) {
  const sim::HexapodScenario s = shortScenario();
  const fusion::MachineModel prior = commission::priorFromNominal(s.nominal(), s.imu);
  fusion::MachineModel m = commission::trueMachineModel(s, 0.0);
  std::vector<commission::ParameterReport> flat = commission::flattenModel(m);
  for (size_t i = 0; i < flat.size(); ++i) {
    const commission::ParameterReport& p = flat[i];
    // a distinct relative move of each parameter, a tenth of its prior sigma
    const double step = (0.1 + 0.01 * static_cast<double>(i % 7)) * commission::flattenModel(prior)[i].sigma;
    commission::setFlatParameter(&m, i, p.estimate + step, p.sigma);
  }
  // The fit's gauge: S_a symmetric (the rotation is in the mount's).
  m.imu.accel_scale_misalignment =
      (0.5 * (m.imu.accel_scale_misalignment + m.imu.accel_scale_misalignment.transpose())).eval();
  m.imu.time_offset = 2.1e-4;  // within the simulator's [0, 1 / rate]
  const sim::HexapodScenario plant = commission::bootstrapScenario(s, m);
  std::string why;
  ASSERT_TRUE(plant.isValid(&why)) << why;
  EXPECT_EQ(plant.moves.size(), s.moves.size());
  const std::vector<commission::ParameterReport> want = commission::flattenModel(m);
  const std::vector<commission::ParameterReport> got =
      commission::flattenModel(commission::trueMachineModel(plant, 0.0));
  const std::vector<commission::ParameterReport> truth = commission::flattenModel(commission::trueMachineModel(s, 0.0));
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const double scale = std::max(std::abs(want[i].estimate), 1e-12);
    EXPECT_NEAR(got[i].estimate, want[i].estimate, 1e-12 * scale) << want[i].name;
    ASSERT_NE(want[i].estimate, truth[i].estimate) << want[i].name << ": the test must move every parameter";
  }
}

// A known bias: a fit that takes the IMU's band limit as its DC group delay puts the time
// offset late by tens of us (identify.hpp BandLimitModel::GroupDelay), a deterministic bias the
// replicas of the identified machine repeat. The bootstrap's correction takes most of it off,
// the corrected sigma is not below the fit's, and only the groups asked for are corrected (the
// time offset and the lever arm here): every other value and sigma is the fit's. "Slow"
// (Release only): three fits and three simulations of the 5.8 s record, 4.7 s at load 0.8,
// 12 s at load 4.4.
TEST(BootstrapCorrection, RemovesTheGroupDelayBiasOfTheTimeOffsetSlow) {
  // The whole 5.8 s record: on its first 3 s (three moves and the one home) the fit's own
  // noise (+23 us against the 29 us bias) left the corrected value at +23 us.
  const sim::HexapodScenario s = shortScenario();
  const uint64_t seed = 9;
  commission::CommissioningSetup u;
  std::string why;
  ASSERT_TRUE(commission::simulateCommissioning(s, seed, false, &u, &why)) << why;
  u.options.band_limit = commission::BandLimitModel::GroupDelay;
  const commission::IdentifyResult fit = commission::identifyMachine(u.record, u.prior, u.options);
  ASSERT_TRUE(fit.usable()) << fit.message;
  commission::BootstrapOptions options = bootstrapOptions(2, 1, seed);
  options.groups = {"time_offset", "imu_lever_arm"};
  const commission::BootstrapResult b = commission::bootstrapCorrection(s, fit, u.prior, u.options, options);
  ASSERT_EQ(b.status, commission::BootstrapStatus::Corrected) << b.message;
  ASSERT_EQ(b.seeds.size(), 2u);
  EXPECT_NE(b.seeds[0], seed);
  EXPECT_NE(b.seeds[0], b.seeds[1]);
  const std::vector<commission::ParameterReport> truth = commission::flattenModel(*u.truth);
  ASSERT_EQ(b.parameters.size(), truth.size());
  size_t i = 0;
  while (i < truth.size() && truth[i].name != "time_offset") ++i;
  ASSERT_LT(i, truth.size());
  const commission::ParameterReport& p = b.parameters[i];
  ASSERT_TRUE(p.bootstrap.has_value());
  ASSERT_TRUE(p.bootstrap->corrected);
  const double before = p.bootstrap->fit_estimate - truth[i].estimate;
  const double after = p.estimate - truth[i].estimate;
  std::printf("time offset error: fit %+.2f us, corrected %+.2f us (bias %+.2f us, spread %.2f us)\n", before * 1e6,
              after * 1e6, p.bootstrap->bias * 1e6, p.bootstrap->spread * 1e6);
  // Measured: fit +34.8 us, bias +33.2 us, corrected +1.6 us (the fit's sigma 9.9 us).
  EXPECT_GT(before, 10e-6);                    // the mechanism is there
  EXPECT_GT(p.bootstrap->bias, 0.5 * before);  // and the replicas see it
  EXPECT_LT(std::abs(after), 0.5 * std::abs(before));
  EXPECT_EQ(b.model.imu.time_offset, p.estimate);  // the corrected model is the list's
  EXPECT_GE(p.sigma, p.bootstrap->fit_sigma);
  EXPECT_NEAR(p.sigma * p.sigma,
              p.bootstrap->fit_sigma * p.bootstrap->fit_sigma + p.bootstrap->spread * p.bootstrap->spread / 2.0,
              1e-6 * p.sigma * p.sigma);
  const std::vector<commission::ParameterReport> model = commission::flattenModel(b.model);
  const std::vector<commission::ParameterReport> fitted = commission::flattenModel(fit.model);
  size_t corrected = 0;
  for (size_t k = 0; k < b.parameters.size(); ++k) {
    const commission::ParameterReport& q = b.parameters[k];
    ASSERT_TRUE(q.bootstrap.has_value()) << q.name;
    const bool asked = q.name == "time_offset" || q.name.rfind("imu_lever_arm[", 0) == 0;
    EXPECT_EQ(q.bootstrap->corrected, asked && fit.parameters[k].observable) << q.name;
    if (q.bootstrap->corrected) {
      ++corrected;
    } else {
      EXPECT_EQ(q.estimate, fit.parameters[k].estimate) << q.name;
      EXPECT_EQ(q.sigma, fit.parameters[k].sigma) << q.name;
      EXPECT_EQ(model[k].estimate, fitted[k].estimate) << q.name;
    }
  }
  EXPECT_EQ(b.corrected.size(), corrected);
  EXPECT_EQ(corrected, 4u);  // the time offset and the lever arm's three
}

TEST(BootstrapCorrection, OptionsNeedTwoReplicasOneIterationAndKnownGroups) {
  std::string why;
  EXPECT_FALSE(bootstrapOptions(1).isValid(&why));
  EXPECT_NE(why.find("replicas"), std::string::npos) << why;
  EXPECT_TRUE(bootstrapOptions(2).isValid(&why));
  EXPECT_FALSE(bootstrapOptions(2, 0).isValid(&why));
  EXPECT_NE(why.find("iterations"), std::string::npos) << why;
  commission::BootstrapOptions groups = bootstrapOptions(2);
  groups.groups = {"center_of_mass", "time_offset", "accel_scale_factor"};
  EXPECT_TRUE(groups.isValid(&why)) << why;
  groups.groups.push_back("center_of_mas");
  EXPECT_FALSE(groups.isValid(&why));
  EXPECT_NE(why.find("unknown parameter group 'center_of_mas'"), std::string::npos) << why;
  EXPECT_NE(commission::bootstrapSeed(7, 0), commission::bootstrapSeed(7, 1));
  EXPECT_NE(commission::bootstrapSeed(7, 0), 7u);
}
