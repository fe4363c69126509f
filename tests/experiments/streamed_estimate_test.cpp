// The streamed `estimate` over recorded files (io::RecordedExperimentReader ->
// experiments::runEstimate -> io::EstimateCsvWriter, as apps/commands/estimate.cpp joins
// them): a malformed row deep in a record stops the run after every row before it was
// processed and written, and estimate.csv ends saying where it stopped.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "hexapose/experiments/estimate_run.hpp"
#include "hexapose/io/csv.hpp"
#include "hexapose/io/csv_stream.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/estimate_csv.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "scratch_files.hpp"

namespace hexapose {
namespace {

const std::string kScratch = "hexapose-streamed-estimate-test";
std::string scratch(const std::string& name) { return test::scratchPath(kScratch, name); }
std::string writeFile(const std::string& name, const std::string& text) {
  return test::writeScratchFile(kScratch, name, text);
}
using test::inputError;
using test::readFile;

/// A recorded experiment on disk: the short move's IMU, encoders, commanded lengths (IK of
/// the commanded poses) and truth, with `imu_line` (if > 0) replaced by a malformed row.
struct RecordFiles {
  std::string imu, encoders, commanded, truth;
  int64_t rows = 0;
};

RecordFiles writeRecord(const experiments::SimulatedEstimate& e, long bad_imu_line) {
  RecordFiles f{scratch("rec-imu.csv"), scratch("rec-encoders.csv"), scratch("rec-commanded.csv"),
                scratch("rec-truth.csv"), static_cast<int64_t>(e.imu.size())};
  {
    io::CsvWriter imu(f.imu, {"t", "ax", "ay", "az", "wx", "wy", "wz"});
    io::CsvWriter enc(f.encoders, {"t", "l1", "l2", "l3", "l4", "l5", "l6"});
    io::CsvWriter cmd(f.commanded, {"t", "l1", "l2", "l3", "l4", "l5", "l6"});
    io::CsvWriter truth(f.truth, {"t", "x", "y", "z", "qw", "qx", "qy", "qz"});
    for (size_t k = 0; k < e.imu.size(); ++k) {
      const imu::ImuSample& s = e.imu[k];
      const double t = s.t;
      imu << t << s.f_i.x() << s.f_i.y() << s.f_i.z() << s.w_i.x() << s.w_i.y() << s.w_i.z();
      imu.endRow();
      const StrutLengths lc = inverseKinematics(e.setup.geometry, e.T_b_p_commanded[k]);
      enc << t;
      cmd << t;
      for (int i = 0; i < 6; ++i) enc << e.encoders[k][i], cmd << lc[i];
      enc.endRow();
      cmd.endRow();
      const Eigen::Quaterniond q = e.T_b_p_truth[k].quaternion();
      const Vec3& p = e.T_b_p_truth[k].p;
      truth << t << p.x() << p.y() << p.z() << q.w() << q.x() << q.y() << q.z();
      truth.endRow();
    }
  }
  if (bad_imu_line > 0) {
    std::string text = readFile(f.imu);
    size_t begin = 0;
    for (long i = 1; i < bad_imu_line; ++i) begin = text.find('\n', begin) + 1;
    const size_t comma = text.find(',', begin);
    text.replace(comma + 1, text.find(',', comma + 1) - comma - 1, "0.1.2");
    writeFile("rec-imu.csv", text);
  }
  return f;
}

// The recorded files as the estimator's source, row by row (as apps/commands/estimate.cpp
// feeds them).
experiments::EstimateSource sourceOf(io::RecordedExperimentReader& files) {
  return [&files](experiments::EstimateInput* in) {
    io::RecordRow row;
    if (!files.next(&row)) return false;
    *in = {row.imu, row.encoders, row.T_b_p_commanded, row.T_b_p_truth};
    return true;
  };
}

TEST(StreamedEstimate, AMalformedRowDeepInTheRecordStopsAfterTheRowsBeforeIt) {
  const io::ScenarioConfig config = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml");
  sim::HexapodScenario scenario = *config.hexapod;
  scenario.rest_before = 0.2;
  scenario.moves.at(0).dwell = 0.3;
  const experiments::SimulatedEstimate e = experiments::simulateForEstimate(scenario, config.seed);
  ASSERT_TRUE(e.ok) << e.message;
  const long bad_line = 902;  // data row 900 (0-based; the header is line 1)
  const RecordFiles f = writeRecord(e, bad_line);
  ASSERT_GT(f.rows, 1000);

  // As `hexapose estimate` runs recorded files (apps/commands/estimate.cpp).
  io::RecordedExperimentReader files(e.setup.geometry, f.imu, f.encoders, f.commanded, f.truth);
  const experiments::EstimateSetup setup =
      experiments::recordedSetup(e.setup.geometry, e.setup.imu_model, files.rateHz());
  EXPECT_NEAR(setup.rate_hz, 1000.0, 1e-6);
  const fusion::CorrectorOptions options = experiments::estimateCorrectorOptions(setup, {});
  const std::string out = scratch("estimate.csv");
  io::EstimateCsvWriter writer(out, true, setup.geometry.p_p_tcp);
  int64_t processed = 0;
  const std::string message = inputError([&] {
    try {
      experiments::runEstimate(setup.geometry, options, true, setup.rate_hz, sourceOf(files),
                               [&](const experiments::EstimateInput&, const fusion::PipelineSample& s) {
                                 writer.write(s, {});
                                 ++processed;
                               });
    } catch (const std::exception& x) {
      writer.stop(x.what());
      throw;
    }
  });
  EXPECT_NE(message.find(f.imu + ":902: column 'ax': expected a number, found '0.1.2'"), std::string::npos) << message;
  EXPECT_EQ(processed, 899);  // data rows 1..899 after the first (row 0 starts the corrector)
  const std::string csv = readFile(out);
  const auto data_rows = std::count(csv.begin(), csv.end(), '\n') - 3;  // header comment, header, trailer
  EXPECT_EQ(data_rows, 899);
  EXPECT_NE(csv.find("\n# stopped at " + f.imu + ":902: column 'ax'"), std::string::npos)
      << csv.substr(csv.size() - 300);
  EXPECT_NE(csv.find("; 899 rows written before it\n"), std::string::npos);
  // The last row written is the one before the bad line (t = 0.899 s).
  const size_t last_row = csv.rfind("\n0.899");
  EXPECT_NE(last_row, std::string::npos);
}

// With --smooth (apps/commands/estimate.cpp): the smoother's open window at the bad row is
// smoothed before the error stops the run, so smoothed.csv too holds every row before it
// (issue 15: nothing lost), then the same trailer.
TEST(StreamedEstimate, WithTheSmootherEveryRowBeforeAMalformedOneIsSmoothedAndWritten) {
  const io::ScenarioConfig config = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml");
  const experiments::SimulatedEstimate e = experiments::simulateForEstimate(*config.hexapod, config.seed);
  ASSERT_TRUE(e.ok) << e.message;
  const long bad_line = 2002;  // data row 2000, inside a smoother window (windows close at rests after 2 s)
  const RecordFiles f = writeRecord(e, bad_line);
  ASSERT_GT(f.rows, 2100);
  io::RecordedExperimentReader files(e.setup.geometry, f.imu, f.encoders, f.commanded, f.truth);
  const experiments::EstimateSetup setup =
      experiments::recordedSetup(e.setup.geometry, e.setup.imu_model, files.rateHz());
  experiments::EstimateChoices choices;
  choices.smooth = true;
  const fusion::CorrectorOptions options = experiments::estimateCorrectorOptions(setup, choices);
  const fusion::SmootherOptions smoother;
  const std::string out = scratch("smoothed.csv");
  io::EstimateCsvWriter smoothed(out, true, setup.geometry.p_p_tcp);
  int64_t filtered = 0, smoothed_rows = 0;
  double last_t = 0.0;
  const std::string message = inputError([&] {
    try {
      experiments::runEstimate(
          setup.geometry, options, true, setup.rate_hz, sourceOf(files),
          [&](const experiments::EstimateInput&, const fusion::PipelineSample&) { ++filtered; }, {}, 4096, &smoother,
          [&](const fusion::PipelineSample& s, const Pose& T_b_p_truth) {
            smoothed.write(s, T_b_p_truth);
            last_t = s.output.t;
            ++smoothed_rows;
          });
    } catch (const std::exception& x) {
      smoothed.stop(x.what());
      throw;
    }
  });
  EXPECT_NE(message.find(f.imu + ":2002: column 'ax'"), std::string::npos) << message;
  EXPECT_EQ(filtered, 1999);
  EXPECT_EQ(smoothed_rows, 1999);
  EXPECT_NEAR(last_t, e.imu[1999].t, 1e-9);
  const std::string csv = readFile(out);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n') - 3, 1999);
  EXPECT_NE(csv.find("\n# stopped at " + f.imu + ":2002: column 'ax'"), std::string::npos);
}

}  // namespace
}  // namespace hexapose
