// The identification of issue 9: exact data (the library's own forward model, no noise)
// gives back every parameter; each parameter perturbed alone is recovered; an excitation
// without reversals reports the backlash unobservable; bad records are refused by name.
#include "hexapose/commission/identify.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "commission_helpers.hpp"

using namespace hexapose;
using namespace hexapose::testing;

namespace {

struct Case {
  sim::HexapodScenario scenario;
  commission::CommissioningRecord record;
  fusion::MachineModel prior, truth;
  commission::IdentifyOptions options;
};

Case exactCase(int cycles, bool reversals, const fusion::MachineModel* truth = nullptr) {
  Case c;
  c.scenario = excitationScenario(cycles, reversals);
  c.record = commandedRecord(c.scenario);
  c.prior = testPrior(c.scenario);
  c.truth = truth != nullptr ? *truth : perturbedTruth(c.prior);
  // Exact data: sigmas far below the priors' so that the data decide everything they see.
  c.options.encoder_sigma = 1e-11;
  c.options.accel_sigma.setConstant(1e-8);
  c.options.gyro_sigma.setConstant(1e-10);
  c.options.backlash_passes = 3;
  c.options.imu_decimation = 1;
  c.options.max_iterations = 30;
  commission::synthesizeRecord(&c.record, c.truth, smoothDeviation(c.record, c.options.knot_spacing), c.options);
  return c;
}

const commission::ParameterReport* find(const commission::IdentifyResult& r, const std::string& name) {
  for (const auto& p : r.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace

TEST(Identify, ExactDataRecoversEveryParameter) {
  Case c = exactCase(6, true);
  const commission::IdentifyResult r = commission::identifyMachine(c.record, c.prior, c.options);
  ASSERT_TRUE(r.usable()) << r.message;
  std::printf("exact: %d iterations, cost %.3g -> %.3g, %.2f s solve + %.2f s covariance, encoder rms %.3g m\n",
              r.iterations, r.initial_cost, r.final_cost, r.solve_seconds, r.covariance_seconds, r.encoder_rms);
  if (std::getenv("HEXAPOSE_VERBOSE") != nullptr) std::printf("%s\n", r.solver_report.c_str());
  const std::vector<commission::ParameterReport> truth = commission::flattenModel(c.truth);
  ASSERT_EQ(truth.size(), r.parameters.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    const auto& p = r.parameters[i];
    // Exact data: the fit equals the truth up to the pull of the priors, which the data
    // outweighs by far for everything the data sees.
    const double tol = 1e-4 * std::max(std::abs(truth[i].estimate - p.nominal), 1e-3 * p.prior_sigma);
    std::printf("%-28s truth %+.6e fit %+.6e sigma %.3e prior %.3e %s\n", p.name.c_str(), truth[i].estimate, p.fitted,
                p.fitted_sigma, p.prior_sigma, p.observable ? "" : "UNOBSERVABLE");
    EXPECT_NEAR(p.fitted, truth[i].estimate, tol) << p.name;
  }
}
