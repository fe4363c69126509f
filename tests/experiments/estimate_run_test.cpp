// The streamed estimate (experiments::runEstimate: PipelineStepper + ErrorTableAccumulator,
// O(1) state) against the in-memory one (fusion::runPipeline + fusion::errorTable).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "hexapose/experiments/estimate_run.hpp"
#include "hexapose/io/scenario_yaml.hpp"

namespace hexapose {
namespace {

/// hexapod-100mm with shorter rests (the move itself is unchanged): about 1.1 s at 1 kHz.
experiments::SimulatedEstimate shortMove() {
  const io::ScenarioConfig config = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml");
  sim::HexapodScenario s = *config.hexapod;
  s.rest_before = 0.2;
  s.moves.at(0).dwell = 0.3;
  experiments::SimulatedEstimate e = experiments::simulateForEstimate(s, config.seed);
  EXPECT_TRUE(e.ok) << e.message;
  return e;
}

void expectSameTable(const std::vector<fusion::ErrorRow>& a, const std::vector<fusion::ErrorRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t r = 0; r < a.size(); ++r) {
    SCOPED_TRACE(a[r].id);
    EXPECT_EQ(a[r].id, b[r].id);
    EXPECT_EQ(a[r].estimate, b[r].estimate);
    EXPECT_EQ(a[r].position_rms, b[r].position_rms);
    EXPECT_EQ(a[r].position_max, b[r].position_max);
    EXPECT_EQ(a[r].rotation_rms, b[r].rotation_rms);
    EXPECT_EQ(a[r].rotation_max, b[r].rotation_max);
    EXPECT_EQ(a[r].mean_fk_iterations, b[r].mean_fk_iterations);
    // The backward pass sums in the opposite order: equal to rounding.
    EXPECT_NEAR(a[r].position_hp20_rms, b[r].position_hp20_rms, 1e-10 * b[r].position_hp20_rms);
    EXPECT_NEAR(a[r].rotation_hp20_rms, b[r].rotation_hp20_rms, 1e-10 * b[r].rotation_hp20_rms);
    EXPECT_TRUE(std::isfinite(a[r].position_hp20_rms));
  }
}

TEST(EstimateRun, StreamedEqualsInMemoryOnAShortRecord) {
  const experiments::SimulatedEstimate e = shortMove();
  const fusion::CorrectorOptions options = experiments::estimateCorrectorOptions(e.setup, {});
  std::vector<fusion::PipelineSample> in_memory;
  const experiments::EstimateSummary m = experiments::runEstimateInMemory(
      e.setup.geometry, options, e.setup.rate_hz, e.imu, e.encoders, e.T_b_p_commanded, e.T_b_p_truth, &in_memory);
  ASSERT_TRUE(m.ok) << m.message;

  size_t k = 0;
  std::vector<fusion::PipelineSample> streamed;
  const experiments::EstimateSummary s = experiments::runEstimate(
      e.setup.geometry, options, true, e.setup.rate_hz,
      [&](experiments::EstimateInput* in) {
        if (k >= e.imu.size()) return false;
        *in = {e.imu[k], e.encoders[k], e.T_b_p_commanded[k], e.T_b_p_truth[k]};
        return ++k, true;
      },
      [&](const experiments::EstimateInput&, const fusion::PipelineSample& p) { streamed.push_back(p); });
  ASSERT_TRUE(s.ok) << s.message;

  ASSERT_EQ(streamed.size(), in_memory.size());
  ASSERT_GT(streamed.size(), 1000u);
  for (size_t i = 0; i < streamed.size(); ++i) {
    ASSERT_EQ(streamed[i].status, in_memory[i].status) << i;
    ASSERT_EQ(streamed[i].output.T_b_p_fused.p, in_memory[i].output.T_b_p_fused.p) << i;
    ASSERT_EQ(streamed[i].output.strut_corrections, in_memory[i].output.strut_corrections) << i;
    ASSERT_EQ(streamed[i].T_b_p_encoder_only.p, in_memory[i].T_b_p_encoder_only.p) << i;
    ASSERT_EQ(streamed[i].T_b_p_imu_only.p, in_memory[i].T_b_p_imu_only.p) << i;
  }
  EXPECT_EQ(s.status_counts, m.status_counts);
  EXPECT_EQ(s.samples, m.samples);
  EXPECT_EQ(s.fused_published, m.fused_published);
  EXPECT_EQ(s.max_correction, m.max_correction);
  EXPECT_EQ(s.summaryLines("nominal"), m.summaryLines("nominal"));
  expectSameTable(s.table, m.table);
  // The fused estimate beats the encoders alone on this move (the table is not all zeros).
  EXPECT_LT(s.table[3].position_rms, 0.5 * s.table[1].position_rms);
}

/// Synthetic samples: random small pose errors around a slow path, n of them.
struct SyntheticRun {
  fusion::PipelineResult result;
  std::vector<Pose> truth, commanded;
};

SyntheticRun synthetic(size_t n) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1e-5);
  const auto jitter = [&](const Pose& T) {
    return Pose{T.R * expSO3(Vec3(noise(rng), noise(rng), noise(rng))), T.p + Vec3(noise(rng), noise(rng), noise(rng))};
  };
  SyntheticRun r;
  r.result.samples.resize(n - 1);
  for (size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    const Pose T{expSO3(Vec3(0.0, 0.0, 0.1 * std::sin(t))), Vec3(0.1 * std::sin(3.0 * t), 0.0, 1.0)};
    r.truth.push_back(T);
    r.commanded.push_back(jitter(T));
    if (k == 0) continue;
    fusion::PipelineSample& s = r.result.samples[k - 1];
    s.T_b_p_encoder_only = jitter(T);
    s.T_b_p_imu_only = jitter(T);
    s.output.T_b_p_fused = jitter(T);
    s.encoder_only_iterations = static_cast<int>(k % 3);
    s.output.fk.iterations = static_cast<int>(k % 2);
  }
  return r;
}

std::vector<fusion::ErrorRow> accumulated(const Geometry& g, const SyntheticRun& r, double rate_hz) {
  fusion::ErrorTableAccumulator acc(g, rate_hz);
  for (size_t k = 0; k < r.result.samples.size(); ++k) acc.add(r.commanded[k + 1], r.result.samples[k], r.truth[k + 1]);
  std::string why;
  std::vector<fusion::ErrorRow> table = acc.finish(&why);
  EXPECT_TRUE(why.empty()) << why;
  return table;
}

TEST(ErrorTableAccumulator, EqualsTheWholeRecordTableAcrossSpillBlocks) {
  // 10 000 samples: the forward pass spills more than two 4096-sample blocks to its file.
  const Geometry g = defaultMachineToolGeometry();
  const SyntheticRun r = synthetic(10000);
  expectSameTable(accumulated(g, r, 1000.0), fusion::errorTable(g, r.result, r.truth, r.commanded, 1000.0));
}

TEST(ErrorTableAccumulator, EqualsTheWholeRecordTableShorterThanThePadding) {
  // 100 samples < the 151 the padding needs: the whole-record filter on the samples kept;
  // 152: the streamed path with the smallest record it takes.
  const Geometry g = defaultMachineToolGeometry();
  for (const size_t n : {101u, 152u, 153u}) {
    SCOPED_TRACE(n);
    const SyntheticRun r = synthetic(n);
    expectSameTable(accumulated(g, r, 1000.0), fusion::errorTable(g, r.result, r.truth, r.commanded, 1000.0));
  }
}

TEST(ErrorTableAccumulator, NoRateNoHp20) {
  const Geometry g = defaultMachineToolGeometry();
  const SyntheticRun r = synthetic(500);
  const std::vector<fusion::ErrorRow> table = accumulated(g, r, 0.0);
  ASSERT_EQ(table.size(), 4u);
  EXPECT_TRUE(std::isnan(table[0].position_hp20_rms));
  EXPECT_GT(table[0].position_rms, 1e-6);
}

// Recorded files state no encoder resolution: a machine file's sets the strut sigma, and
// without one the options say it is unknown (estimate prints a note) instead of silently
// running with the corrector's 20 um.
TEST(EstimateRun, TheMachineFilesEncoderResolutionSetsTheStrutSigmaOfARecordedSetup) {
  const io::ScenarioConfig config = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml");
  const experiments::EstimateSetup recorded =
      experiments::recordedSetup(config.hexapod->geometry, config.hexapod->imu, 1000.0, 60.0, 1.47e7);
  ASSERT_EQ(recorded.encoder_resolution, 0.0);
  experiments::EstimateChoices choices;
  choices.machine = recorded.nominal;
  const fusion::CorrectorOptions unknown = experiments::estimateCorrectorOptions(recorded, choices);
  EXPECT_EQ(unknown.strut_length_sigma, fusion::CorrectorOptions{}.strut_length_sigma);
  EXPECT_TRUE(experiments::encoderResolutionUnknown(choices, unknown));

  choices.machine->encoder_resolution = 2e-6;
  const fusion::CorrectorOptions stated = experiments::estimateCorrectorOptions(recorded, choices);
  EXPECT_DOUBLE_EQ(stated.strut_length_sigma, 2e-6 / std::sqrt(12.0));
  EXPECT_FALSE(experiments::encoderResolutionUnknown(choices, stated));

  // The machine file's resolution wins over the scenario's drawing (1 um); --strut-sigma over both.
  const experiments::EstimateSetup simulated = experiments::simulatedSetup(*config.hexapod);
  ASSERT_EQ(simulated.encoder_resolution, 1e-6);
  EXPECT_DOUBLE_EQ(experiments::estimateCorrectorOptions(simulated, choices).strut_length_sigma,
                   2e-6 / std::sqrt(12.0));
  choices.strut_sigma = 5e-6;
  EXPECT_EQ(experiments::estimateCorrectorOptions(simulated, choices).strut_length_sigma, 5e-6);
}

}  // namespace
}  // namespace hexapose
