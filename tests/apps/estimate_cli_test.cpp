#include <gtest/gtest.h>

#include <algorithm>

#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";

TEST(EstimateCli, PrintsTheErrorTableAndWritesTheEstimate) {
  const std::string dir = test::scratchDir("estimate");
  const auto r =
      test::runCommand(kExe + " estimate --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"commanded (no measurement)", "encoder FK alone", "IMU strapdown alone",
                          "hexapose fused (per-strut EKF)", "corrector statuses: ok"}) {
    EXPECT_NE(r.output.find(row), std::string::npos) << row << "\n" << r.output;
  }
  const std::string csv = test::readFile(dir + "/estimate.csv");
  EXPECT_NE(csv.find("t,x,y,z,qw,qx,qy,qz,status,fk_iterations"), std::string::npos);
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 2000);
}

TEST(EstimateCli, RefusesAStrutTestBedScenario) {
  const auto r = test::runCommand(kExe + " estimate --scenario " + kConfig + "/scenarios/strut-100mm.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("strut-100mm.yaml: key 'kind': estimate needs a hexapod scenario"), std::string::npos)
      << r.output;
}

TEST(EstimateCli, RefusesASingleAxisSensor) {
  const auto r = test::runCommand(kExe + " estimate --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml --sensor " +
                                  kConfig + "/sensors/kistler-8304b2.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("kistler-8304b2.yaml: key 'kind': --sensor needs a six-axis-imu"), std::string::npos)
      << r.output;
}

class EstimateFromFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::scratchDir("estimate-files");
    const auto r =
        test::runCommand(kExe + " simulate --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml --out " + dir_);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static std::string filesArgs(const std::string& encoders = "") {
    const std::string run = dir_ + "/run-01/";
    return " --imu " + run + "imu.csv --encoders " + (encoders.empty() ? run + "encoders.csv" : encoders) +
           " --commanded " + run + "commanded.csv --sensor " + dir_ + "/sensor.yaml --geometry " + dir_ +
           "/geometry.yaml";
  }
  static std::string tableOf(const std::string& output) { return output.substr(output.find("TCP error")); }
  static inline std::string dir_;
};

TEST_F(EstimateFromFiles, RecordedFilesGiveTheSameTableAsTheSimulation) {
  const auto simulated =
      test::runCommand(kExe + " estimate --no-compliance --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml");
  const auto files = test::runCommand(kExe + " estimate" + filesArgs() + " --truth " + dir_ + "/run-01/truth.csv");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  ASSERT_EQ(files.exit_code, 0) << files.output;
  const std::string a = tableOf(simulated.output), b = tableOf(files.output);
  EXPECT_EQ(a.substr(0, a.find("corrector statuses")), b.substr(0, b.find("corrector statuses")));
}

TEST_F(EstimateFromFiles, WithoutTruthItStillCorrects) {
  const auto r = test::runCommand(kExe + " estimate" + filesArgs() + " --out " + dir_ + "/est");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("TCP error"), std::string::npos);
  const std::string csv = test::readFile(dir_ + "/est/estimate.csv");
  EXPECT_NE(csv.find("dl6\n"), std::string::npos) << csv.substr(0, 300);
}

TEST_F(EstimateFromFiles, MismatchedTimesNameTheFileAndLine) {
  std::string encoders = test::readFile(dir_ + "/run-01/encoders.csv");
  const size_t line = encoders.find("\n0.002,");
  ASSERT_NE(line, std::string::npos);
  encoders.replace(line, 7, "\n0.0025,");
  test::writeFile(dir_ + "/shifted.csv", encoders);
  const auto r = test::runCommand(kExe + " estimate" + filesArgs(dir_ + "/shifted.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("shifted.csv:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("must be sampled at the same times"), std::string::npos) << r.output;
}

TEST_F(EstimateFromFiles, MissingInputsAreNamed) {
  const auto r = test::runCommand(kExe + " estimate --imu " + dir_ + "/run-01/imu.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("needs --imu, --encoders, --commanded and --sensor"), std::string::npos) << r.output;
}

// A number the command would silently have taken as "not given" (a negative seed or gain, a zero
// or NaN sigma or mass) or ignored (a seed without a scenario, a mass without its stiffness, a
// closed-loop flag without --closed-loop) stops with one line naming the flag, exit 2. All are
// refused while the flags are parsed: no case simulates or reads a file.
TEST(EstimateCli, BadNumbersGiveOneLineNamingTheOption) {
  struct Case {
    std::string flags, expected;
  };
  const std::string scenario = " --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml";
  const std::string files = " --imu i.csv --encoders e.csv --commanded c.csv --sensor s.yaml";
  for (const Case& c : {
           Case{scenario + " --seed -1", "--seed: expected a seed >= 0, got '-1'"},
           Case{files + " --seed 3", "--seed requires --scenario"},
           Case{scenario + " --strut-sigma 0", "--strut-sigma: expected a length sigma [m] > 0 and finite, got '0'"},
           Case{scenario + " --strut-sigma nan",
                "--strut-sigma: expected a length sigma [m] > 0 and finite, got 'nan'"},
           Case{scenario + " --strut-sigma abc", "--strut-sigma"},
           Case{scenario + " --process-force-sigma inf",
                "--process-force-sigma: expected a force sigma [N] >= 0 and finite, got 'inf'"},
           Case{scenario + " --process-force-sigma -1", "--process-force-sigma: expected a force sigma [N] >= 0"},
           Case{files + " --platform-mass nan --strut-stiffness 1e7",
                "--platform-mass: expected a mass [kg] > 0 and finite, got 'nan'"},
           Case{files + " --platform-mass 60 --strut-stiffness 0",
                "--strut-stiffness: expected a stiffness [N/m] > 0 and finite, got '0'"},
           Case{files + " --platform-mass 60", "--platform-mass requires --strut-stiffness"},
           Case{files + " --strut-stiffness 1e7", "--strut-stiffness requires --platform-mass"},
           Case{scenario + " --platform-mass 60 --strut-stiffness 1e7", "excludes --platform-mass"},
           Case{scenario + " --integral-gain 5", "--integral-gain requires --closed-loop"},
           Case{scenario + " --damping-gain 0.01", "--damping-gain requires --closed-loop"},
           Case{scenario + " --plots p", "--plots requires --closed-loop"},
           Case{scenario + " --closed-loop --integral-gain -1",
                "--integral-gain: expected a gain [1/s] >= 0 and finite, got '-1'"},
           Case{scenario + " --closed-loop --integral-gain nan", "--integral-gain: expected a gain [1/s] >= 0"},
           Case{scenario + " --closed-loop --damping-gain inf",
                "--damping-gain: expected a gain [s] >= 0 and finite, got 'inf'"},
           Case{scenario + " --closed-loop --compliance-tolerance 0.3", "--compliance-tolerance requires --machine"},
           Case{scenario + " --closed-loop --machine m.yaml --compliance-tolerance -0.5",
                "--compliance-tolerance: expected a relative tolerance >= 0 and < 1, got '-0.5'"},
           Case{scenario + " --closed-loop --machine m.yaml --compliance-tolerance 1",
                "--compliance-tolerance: expected a relative tolerance >= 0 and < 1, got '1'"},
       }) {
    const auto r = test::runCommand(kExe + " estimate" + c.flags);
    EXPECT_EQ(test::oneLineErrorMismatch(r, "estimate", c.expected), "") << c.flags;
  }
}

}  // namespace
}  // namespace hexapose
