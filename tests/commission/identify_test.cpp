// The identification of issue 9: exact data (the library's own forward model, no noise)
// gives back every parameter; each parameter perturbed alone is recovered; an excitation
// without reversals reports the backlash unobservable; bad records are refused by name.
#include "hexapose/commission/identify.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "commission_helpers.hpp"
#include "hexapose/commission/chunks.hpp"
#include "hexapose/commission/simulated.hpp"
#include "sanitized.hpp"

using namespace hexapose;
using namespace hexapose::testing;

namespace {

// Under AddressSanitizer (the CI's clang -O1 tree) the same checks run on shorter records.
// (Until this used sanitized.hpp it tested GCC's __SANITIZE_ADDRESS__ only, so the clang tree
// ran the full records.)
using test::kSanitized;

struct Case {
  sim::HexapodScenario scenario;
  commission::CommissioningRecord record;
  fusion::MachineModel prior, truth;
  commission::IdentifyOptions options;
};

/// `dwell` >= 0 replaces every move's rest after it [s].
Case exactCase(int cycles, bool reversals, const fusion::MachineModel* truth = nullptr, double knot_spacing = 0.002,
               double dwell = -1.0) {
  Case c;
  c.scenario = excitationScenario(cycles, reversals);
  if (dwell >= 0.0)
    for (sim::TcpMove& m : c.scenario.moves) m.dwell = dwell;
  c.record = commandedRecord(c.scenario);
  c.prior = testPrior(c.scenario);
  c.truth = truth != nullptr ? *truth : perturbedTruth(c.prior);
  // Exact data: sigmas far below the priors' so that the data decide everything they see.
  c.options.encoder_sigma = 1e-11;
  c.options.accel_sigma.setConstant(1e-8);
  c.options.gyro_sigma.setConstant(1e-10);
  c.options.backlash_passes = 3;
  c.options.imu_decimation = 1;
  c.options.knot_spacing = knot_spacing;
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
  Case c = exactCase(kSanitized ? 1 : 2, true);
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

// One group at a time away from the nominal (the rest at the nominal): the fit moves that
// group to the truth and leaves the others at the nominal.
TEST(Identify, EachParameterPerturbedAloneIsRecovered) {
  const sim::HexapodScenario s = excitationScenario(1, true);
  const fusion::MachineModel nominal = testPrior(s);
  const fusion::MachineModel all = perturbedTruth(nominal);
  const std::vector<commission::ParameterReport> nominal_flat = commission::flattenModel(nominal);
  for (int group = 0; group < 6; ++group) {
    if (kSanitized && group % 2 == 1) continue;  // half the groups under ASan (time)
    fusion::MachineModel truth = nominal;
    const char* what = "";
    switch (group) {
      case 0:
        truth.flex.mass_over_stiffness = all.flex.mass_over_stiffness, what = "mass_over_stiffness";
        break;
      case 1:
        truth.backlash = all.backlash, what = "backlash";
        break;
      case 2:
        truth.flex.p_p_cg = all.flex.p_p_cg, what = "center_of_mass";
        break;
      case 3:
        truth.imu.accel_bias = all.imu.accel_bias, truth.imu.gyro_bias = all.imu.gyro_bias, what = "bias";
        break;
      case 4:
        truth.imu.time_offset = all.imu.time_offset, what = "time_offset";
        break;
      case 5:
        truth.imu.lever_arm = all.imu.lever_arm, truth.imu.mount_rotation = all.imu.mount_rotation, what = "imu_";
        break;
    }
    Case c = exactCase(1, true, &truth, 0.004);
    c.options.covariance = false;
    c.options.imu_decimation = 2;
    c.options.backlash_passes = group == 1 ? 3 : 1;
    const commission::IdentifyResult r = commission::identifyMachine(c.record, c.prior, c.options);
    ASSERT_TRUE(r.usable()) << what << ": " << r.message;
    const std::vector<commission::ParameterReport> t = commission::flattenModel(truth);
    for (size_t i = 0; i < t.size(); ++i) {
      const double moved = std::abs(t[i].estimate - nominal_flat[i].estimate);
      const double tol = std::max(1e-4 * moved, 1e-5 * nominal_flat[i].prior_sigma);
      EXPECT_NEAR(r.parameters[i].fitted, t[i].estimate, tol) << what << " perturbed, " << t[i].name;
    }
  }
}

// Observability comes from the weights and the excitation, not from the noise draw: exact
// data with the weights of an industrial MEMS IMU and a 1 um encoder. Moves that reverse
// every strut see every backlash; moves that never come back leave it at its prior.
TEST(Identify, BacklashWithoutReversalsIsUnobservable) {
  for (const bool reversals : {true, false}) {
    Case c = exactCase(reversals ? 1 : 2, reversals, nullptr, 0.004);
    c.options.encoder_sigma = 1e-6 / std::sqrt(12.0);
    c.options.accel_sigma.setConstant(1.3e-2);
    c.options.gyro_sigma.setConstant(8e-4);
    c.options.backlash_passes = 1;
    const commission::IdentifyResult r = commission::identifyMachine(c.record, c.prior, c.options);
    ASSERT_TRUE(r.usable()) << r.message;
    for (int k = 0; k < 6; ++k) {
      const commission::ParameterReport* p = find(r, "backlash[" + std::to_string(k) + "]");
      ASSERT_NE(p, nullptr);
      std::printf("reversals %d backlash[%d] sigma %.3g um (prior %.3g um)\n", reversals, k, p->fitted_sigma * 1e6,
                  p->prior_sigma * 1e6);
      EXPECT_EQ(p->observable, reversals) << p->name;
      if (!reversals) {
        EXPECT_EQ(p->estimate, p->nominal);
        EXPECT_EQ(p->sigma, p->prior_sigma);
        EXPECT_EQ(r.model.backlash[k], c.prior.backlash[k]);
      }
    }
  }
}

// The quantisation's correlation in the sigmas (IdentifyOptions::encoder_resolution) changes
// the sigmas, not the estimate: with and without a resolution the estimate, the observability
// and the white sigma are the same bit for bit; without one the sigma is the white one (and
// the note says so), with one the backlash's (which the play crossings inform, where a strut's
// encoder side stands while its motor reverses: one count for all of the crossing's samples)
// is not. (That a rest is one error however long: BandedCovariance.ARestIsOneErrorHoweverLong.)
TEST(Identify, QuantisationChangesTheSigmasNotTheEstimate) {
  Case c = exactCase(1, true, nullptr, 0.004);
  c.options.encoder_sigma = 1e-6 / std::sqrt(12.0);
  c.options.accel_sigma.setConstant(1.3e-2);
  c.options.gyro_sigma.setConstant(8e-4);
  c.options.backlash_passes = 1;
  c.options.encoder_resolution = 1e-6;
  // White is the white sigma even with a resolution, and says nothing
  c.options.quantisation_correlation = commission::QuantisationCorrelation::White;
  const commission::IdentifyResult white = commission::identifyMachine(c.record, c.prior, c.options);
  c.options.quantisation_correlation = commission::QuantisationCorrelation::Travel;
  const commission::IdentifyResult with = commission::identifyMachine(c.record, c.prior, c.options);
  c.options.encoder_resolution = 0.0;
  const commission::IdentifyResult without = commission::identifyMachine(c.record, c.prior, c.options);
  ASSERT_TRUE(white.usable()) << white.message;
  ASSERT_TRUE(with.usable()) << with.message;
  ASSERT_TRUE(without.usable()) << without.message;
  EXPECT_FALSE(white.sigma_with_quantisation);
  EXPECT_TRUE(white.sigma_note.empty()) << white.sigma_note;
  EXPECT_TRUE(with.sigma_with_quantisation);
  EXPECT_FALSE(without.sigma_with_quantisation);
  EXPECT_NE(without.sigma_note.find("no encoder resolution"), std::string::npos) << without.sigma_note;
  ASSERT_EQ(white.parameters.size(), without.parameters.size());
  for (size_t i = 0; i < white.parameters.size(); ++i) {
    EXPECT_EQ(white.parameters[i].fitted_sigma, without.parameters[i].white_sigma) << white.parameters[i].name;
  }
  ASSERT_EQ(with.parameters.size(), without.parameters.size());
  for (size_t i = 0; i < with.parameters.size(); ++i) {
    const commission::ParameterReport &p = with.parameters[i], &q = without.parameters[i];
    EXPECT_EQ(p.fitted, q.fitted) << p.name;  // the estimate: bit for bit
    EXPECT_EQ(p.estimate, q.estimate) << p.name;
    EXPECT_EQ(p.observable, q.observable) << p.name;
    EXPECT_EQ(p.white_sigma, q.white_sigma) << p.name;
    EXPECT_EQ(q.fitted_sigma, q.white_sigma) << p.name;  // no resolution: the white sigma
  }
  for (int k = 0; k < 6; ++k) {
    const commission::ParameterReport* b = find(with, "backlash[" + std::to_string(k) + "]");
    ASSERT_NE(b, nullptr);
    std::printf("%s: white %.4g um, with the quantisation's correlation %.4g um\n", b->name.c_str(),
                b->white_sigma * 1e6, b->fitted_sigma * 1e6);
    EXPECT_GT(std::abs(b->fitted_sigma / b->white_sigma - 1.0), 0.01) << b->name;
  }
}

namespace {
std::string recordError(const commission::CommissioningRecord& r) {
  std::string why;
  return commission::checkRecord(r, 2e-3, &why) ? "" : why;
}
}  // namespace

TEST(Identify, BadRecordsAreRefusedByName) {
  Case c = exactCase(1, true);
  EXPECT_EQ(recordError(c.record), "");
  {
    auto r = c.record;
    r.encoders.pop_back();
    EXPECT_NE(recordError(r).find("the encoder record has"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;
    r.imu.pop_back();
    EXPECT_NE(recordError(r).find("the IMU record has"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;
    for (auto& s : r.imu) s.t += 0.0003;  // another clock
    EXPECT_NE(recordError(r).find("must share one clock"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;
    r.t[10] += 0.0004;
    EXPECT_NE(recordError(r).find("encoder clock sample 11"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;  // a geometry that does not match the lengths: another machine's joints
    r.geometry.strut_max = r.commanded[0].minCoeff() - 0.01;
    r.geometry.strut_min = 0.1;
    EXPECT_NE(recordError(r).find("outside the geometry's stroke"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;  // excitation outside the stroke
    r.commanded[500][3] = r.geometry.strut_max + 0.001;
    r.encoders[500][3] = r.commanded[500][3];
    EXPECT_NE(recordError(r).find("commanded sample 501 puts strut 4"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;  // encoders of another machine
    for (auto& z : r.encoders) z[2] += 0.01;
    EXPECT_NE(recordError(r).find("do not belong together"), std::string::npos) << recordError(r);
  }
  {
    auto r = c.record;
    r.imu[7].f_i.x() = std::nan("");
    EXPECT_NE(recordError(r).find("IMU sample 8 is not finite"), std::string::npos) << recordError(r);
  }
  // A record from files names the file each problem is in.
  c.record.sources = {"imu.csv", "encoders.csv", "commanded.csv", "geometry.yaml"};
  {
    auto r = c.record;
    r.imu[7].w_i.z() = std::nan("");
    EXPECT_EQ(recordError(r).rfind("imu.csv: IMU sample 8", 0), 0u) << recordError(r);
  }
  {
    auto r = c.record;
    r.commanded[500][3] = r.geometry.strut_max + 0.001;
    r.encoders[500][3] = r.commanded[500][3];
    EXPECT_EQ(recordError(r).rfind("geometry.yaml / commanded.csv: commanded sample 501", 0), 0u) << recordError(r);
  }
  {
    auto r = c.record;
    for (auto& z : r.encoders) z[2] += 0.01;
    EXPECT_EQ(recordError(r).rfind("encoders.csv / geometry.yaml: encoder sample 1", 0), 0u) << recordError(r);
  }
  // recordFromSeries takes the IMU's clock and the site's gravity.
  const commission::CommissioningRecord f =
      commission::recordFromSeries(c.record.geometry, c.record.imu, c.record.encoders, c.record.commanded, {});
  EXPECT_EQ(f.t, c.record.t);
  EXPECT_LT((f.g_b - c.record.g_b).norm(), 1e-12);
  EXPECT_EQ(recordError(f), "");
}

TEST(Identify, ParametersJsonHasOneObjectPerParameter) {
  const fusion::MachineModel m = testPrior(excitationScenario(1, true));
  std::vector<commission::ParameterReport> p = commission::flattenModel(m);
  p[0].sigma = std::nan("");
  const std::string js = commission::parametersJson(p, &p);
  EXPECT_EQ(js.front(), '[');
  size_t objects = 0;
  for (size_t at = js.find("{\"name\": "); at != std::string::npos; at = js.find("{\"name\": ", at + 1)) ++objects;
  EXPECT_EQ(objects, p.size());
  EXPECT_NE(js.find("\"name\": \"mass_over_stiffness[0]\", \"unit\": \"s^2\""), std::string::npos);
  EXPECT_NE(js.find("\"sigma\": null"), std::string::npos);  // a non-finite number
  EXPECT_NE(js.find("\"time_offset\""), std::string::npos);
  EXPECT_NE(js.find("\"truth\": "), std::string::npos);
  EXPECT_EQ(commission::parametersJson(p).find("\"truth\""), std::string::npos);
  // The tables' units.
  EXPECT_EQ(commission::displayUnit("backlash[2]", "m").unit, "um");
  EXPECT_DOUBLE_EQ(commission::displayUnit("gyro_bias[0]", "rad/s").scale, 180.0 / M_PI * 3600.0);
  EXPECT_EQ(commission::displayUnit("accel_misalignment[0][1]", "1").unit, "ppm");
  EXPECT_EQ(commission::displayUnit("inertia_over_mass[1]", "m^2").unit, "m^2");
}

// Through the sensor's band limit (the 200 Hz Butterworth of the industrial MEMS file as
// its impulse response): exact filtered data give back the parameters the filter lets through.
// "Slow" (the sanitizer pass skips it, CI time): 14 s in Release but 142 s under ASan, where the
// Identify tests above run the same residuals and solver on shorter records.
TEST(Identify, ExactDataThroughTheBandLimitSlow) {
  sim::HexapodScenario s = excitationScenario(1, true);
  s.imu.accelerometer.band_limit_hz = 200.0;
  const commission::IdentifyOptions band = commission::optionsFor(s.imu, s.sample_rate_hz, 1e-6);
  ASSERT_GT(band.imu_filter.size(), 3u);
  std::printf("impulse response (%zu taps):", band.imu_filter.size());
  for (double h : band.imu_filter) std::printf(" %.4f", h);
  std::printf("\n");
  Case c;
  c.scenario = s;
  c.record = commandedRecord(s);
  c.prior = testPrior(s);
  c.truth = perturbedTruth(c.prior);
  c.options.encoder_sigma = 1e-11;
  c.options.accel_sigma.setConstant(1e-8);
  c.options.gyro_sigma.setConstant(1e-10);
  c.options.backlash_passes = 3;
  c.options.imu_decimation = 1;
  c.options.imu_filter = band.imu_filter;
  if (kSanitized) c.options.knot_spacing = 0.004;  // fewer unknowns under ASan (time)
  c.options.covariance = false;                    // the fit is the check here (and the time)
  if (kSanitized) c.options.backlash_passes = 2;
  commission::synthesizeRecord(&c.record, c.truth, smoothDeviation(c.record, c.options.knot_spacing), c.options);
  const commission::IdentifyResult r = commission::identifyMachine(c.record, c.prior, c.options);
  ASSERT_TRUE(r.usable()) << r.message;
  const std::vector<commission::ParameterReport> truth = commission::flattenModel(c.truth);
  for (size_t i = 0; i < truth.size(); ++i) {
    const auto& p = r.parameters[i];
    const double tol = 1e-4 * std::max(std::abs(truth[i].estimate - p.nominal), 1e-3 * p.prior_sigma);
    EXPECT_NEAR(p.fitted, truth[i].estimate, tol) << p.name;
  }
}

// The time offset through the band limit (issue 9: +30 us on every seed of the 60 s MEMS
// commissioning with 2.5 us sigmas). Exact data through the 200 Hz Butterworth's impulse
// response, weighed as the MEMS IMU and the 1 um encoders are (noise-free, so no seed decides):
// the band limit's group delay grows with frequency (973 us at DC, 1018 us at 40 Hz), the
// encoders fix the deviation's 40 Hz part, and a fit that takes the band limit as its DC group
// delay moves the time offset to match that part's phase; the fit through the impulse
// response (BandLimitModel::Filtered, the default) finds it within its sigma. "Slow" (Release
// only, CI time): two fits of a 2-cycle record through the filtered residual, 8-20 s at load 2-8.
TEST(Identify, TimeOffsetThroughTheBandLimitIsUnbiasedSlow) {
  sim::HexapodScenario s = excitationScenario(2, true);
  s.imu.accelerometer.band_limit_hz = 200.0;
  Case c;
  c.scenario = s;
  c.record = commandedRecord(s);
  c.prior = testPrior(s);
  c.truth = perturbedTruth(c.prior);
  commission::IdentifyOptions o = commission::optionsFor(s.imu, s.sample_rate_hz, 1e-6);
  ASSERT_GT(o.imu_filter.size(), 3u);
  EXPECT_EQ(o.band_limit, commission::BandLimitModel::Filtered);
  // The MEMS file's per-sample sigmas at 1 kHz: 60 ug/rtHz and 0.15 deg/rth times sqrt(1 kHz).
  o.accel_sigma.setConstant(60e-6 * 9.80665 * std::sqrt(1000.0));
  o.gyro_sigma.setConstant(0.15 * M_PI / 180.0 / 60.0 * std::sqrt(1000.0));
  // With these sigmas optionsFor leaves phi'' out of the flex load (the scenario's own gyro
  // let it in: the group-delay control then gave +9.8 us, not the +13.7 us below).
  o.load_angular_acceleration = o.gyro_sigma.maxCoeff() / o.knot_spacing < commission::kLoadPhiDdMaxNoise;
  ASSERT_FALSE(o.load_angular_acceleration);
  o.covariance = true;
  // A deviation with a 70 Hz part the encoders see (10 um, 20 urad; the group delay there is 1106 us).
  commission::DeviationSpline deviation = smoothDeviation(c.record, o.knot_spacing);
  for (size_t j = 0; j < deviation.control.size(); ++j) {
    const double t = deviation.t0 + (static_cast<double>(j) - 1.0) * deviation.h;
    for (int k = 0; k < 6; ++k) deviation.control[j][k] += (k < 3 ? 1e-5 : 2e-5) * std::sin(2.0 * M_PI * 70.0 * t + k);
  }
  commission::synthesizeRecord(&c.record, c.truth, deviation, o);
  const double truth = c.truth.imu.time_offset;
  for (const auto model : {commission::BandLimitModel::Filtered, commission::BandLimitModel::GroupDelay}) {
    commission::IdentifyOptions fit = o;
    fit.band_limit = model;
    fit.covariance = model == commission::BandLimitModel::Filtered;  // the control needs no sigma (time)
    const commission::IdentifyResult r = commission::identifyMachine(c.record, c.prior, fit);
    ASSERT_TRUE(r.usable()) << r.message;
    const commission::ParameterReport* p = find(r, "time_offset");
    ASSERT_NE(p, nullptr);
    const double error = p->fitted - truth;
    std::printf("%s: time offset %.2f us - truth %.2f us = %+.2f us\n", commission::toString(model), p->fitted * 1e6,
                truth * 1e6, error * 1e6);
    if (model == commission::BandLimitModel::Filtered) {
      ASSERT_TRUE(p->observable);
      EXPECT_LT(std::abs(error), 3.0 * p->sigma);  // measured -0.5 us, sigma 6.6 us
      EXPECT_LT(std::abs(error), 5e-6);
    } else {  // the control: the fit before, +13.7 us on the same data, fails the bound above
      EXPECT_GT(std::abs(error), 10e-6);
    }
  }
}

// Issue 15: a long record is identified chunk by chunk. chunksOf covers every sample once and
// cuts at rests; the chunks' fits, combined by their information with the prior counted once,
// give back the exact parameters to within 10 % of their distance from the nominal (the whole
// record: 1e-4). Not exact: a chunk does not know where the play sits at its cut (it models an
// unknown but centred start, while after a move the play rests on a flank), so the first
// motion of each strut after a cut misfits by up to half the backlash; measured worst 8.5 %
// (gyro_misalignment[1][2]), most within 4 %. This and the next: "Slow", Release only (15 and
// 10 s; 69 and 60 s under ASan).
TEST(Identify, ChunksCutAtRestsCombineToTheExactParametersSlow) {
  Case c = exactCase(3, true, nullptr, 0.004);
  c.options.imu_decimation = 2;
  // Without the deviation's angular acceleration in the flex load (residuals.hpp, EncoderResidual)
  // one 1.2-s chunk of this exact record needs 31-40 iterations to converge (30 before).
  c.options.max_iterations = 40;
  const size_t n = c.record.t.size();
  size_t covered = 0;
  int chunks = 0;
  const commission::ChunkSource next = commission::chunksOf(c.record, 1.2);
  commission::CommissioningRecord chunk;
  std::string why;
  while (next(&chunk, &why)) {
    ASSERT_EQ(chunk.t.size(), chunk.imu.size());
    EXPECT_EQ(chunk.t.front(), c.record.t[covered]);
    covered += chunk.t.size();
    ++chunks;
    if (covered < n) {
      EXPECT_TRUE(commission::commandedAtRest(c.record.commanded, covered)) << "cut at " << covered;
    }
  }
  EXPECT_EQ(covered, n);
  ASSERT_GE(chunks, 2);

  const commission::IdentifyResult r =
      commission::identifyInChunks(commission::chunksOf(c.record, 1.2), c.prior, c.options, 2e-3);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_EQ(r.chunks, chunks);
  EXPECT_EQ(r.samples, n);
  const std::vector<commission::ParameterReport> truth = commission::flattenModel(c.truth);
  ASSERT_EQ(truth.size(), r.parameters.size());
  for (size_t i = 0; i < truth.size(); ++i) {
    const auto& p = r.parameters[i];
    const double tol = 0.1 * std::max(std::abs(truth[i].estimate - p.nominal), 1e-3 * p.prior_sigma);
    EXPECT_NEAR(p.fitted, truth[i].estimate, tol) << p.name;
    EXPECT_GT(p.fitted_sigma, 0.0) << p.name;
  }
}

// Issue 15, the documented decimation (--chunk-every): every k-th chunk is solved, the others
// are read, checked and counted. The result is exactly that of the chunks solved alone.
TEST(Identify, DecimatedChunksEqualTheSolvedChunksAloneSlow) {
  Case c = exactCase(3, true, nullptr, 0.004);
  c.options.imu_decimation = 2;
  std::vector<commission::CommissioningRecord> all;
  {
    const commission::ChunkSource next = commission::chunksOf(c.record, 1.05);
    commission::CommissioningRecord chunk;
    std::string why;
    while (next(&chunk, &why)) all.push_back(chunk);
  }
  ASSERT_GE(all.size(), 3u);  // chunks are >= 1 s (checkRecord)
  constexpr int kEvery = 2;
  std::vector<double> starts;
  size_t solved_samples = 0;
  size_t k = 0;
  const commission::ChunkSource solved_only = [&](commission::CommissioningRecord* chunk, std::string*) {
    if (k >= all.size()) return false;
    *chunk = all[k];
    starts.push_back(chunk->t.front());
    solved_samples += chunk->t.size();
    k += kEvery;
    return true;
  };
  const commission::IdentifyResult alone = commission::identifyInChunks(solved_only, c.prior, c.options, 2e-3);
  const commission::IdentifyResult r =
      commission::identifyInChunks(commission::chunksOf(c.record, 1.05), c.prior, c.options, 2e-3, kEvery);
  // (a short exact chunk may stop at max_iterations: NoConvergence, still combined; the same in both)
  ASSERT_NE(alone.status, commission::IdentifyStatus::SolverFailed) << alone.message;
  ASSERT_EQ(r.status, alone.status) << r.message;
  const int solved = static_cast<int>((all.size() + kEvery - 1) / kEvery);
  EXPECT_EQ(r.chunks, solved);
  EXPECT_EQ(r.chunks_skipped, static_cast<int>(all.size()) - solved);
  EXPECT_EQ(r.samples, solved_samples);
  EXPECT_EQ(r.samples + r.samples_skipped, c.record.t.size());
  EXPECT_EQ(r.chunk_starts, starts);
  EXPECT_EQ(alone.chunks_skipped, 0);
  ASSERT_EQ(r.parameters.size(), alone.parameters.size());
  for (size_t i = 0; i < r.parameters.size(); ++i) {
    // the same problems (to Ceres' threaded sums): equal far inside a sigma
    const double sigma = alone.parameters[i].fitted_sigma;
    EXPECT_NEAR(r.parameters[i].fitted, alone.parameters[i].fitted, 1e-6 * sigma) << r.parameters[i].name;
    EXPECT_NEAR(r.parameters[i].fitted_sigma, sigma, 1e-6 * sigma) << r.parameters[i].name;
  }
  const std::string line = commission::describeDecimation(r, 1000.0, kEvery);
  EXPECT_NE(line.find("--chunk-every 2): " + std::to_string(solved) + " of " + std::to_string(all.size()) + " chunks"),
            std::string::npos)
      << line;
}
