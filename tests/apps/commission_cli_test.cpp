// hexapose commission --sensor (issue 9): the simulated IMU and the prior from another sensor
// file than the scenario's, and bad sensor files stopped with one line naming file and key.
// The two full commissioning runs are *Slow (Release pass only): 1.7 and 3.7 s there, 53 and
// 128 s under the sanitizers, where the Identify suite runs the same library code.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "hexapose/io/machine_yaml.hpp"
#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";
const std::string kShort = HEXAPOSE_SOURCE_DIR "/tests/commission/data/commission-short.yaml";

TEST(CommissionCli, SensorReplacesTheScenariosImuAndPriorSlow) {
  const std::string dir = test::scratchDir("commission-sensor");
  const std::string nav = kConfig + "/sensors/navigation-grade.yaml";
  const auto r = test::runCommand(kExe + " commission --scenario " + kShort + " --sensor " + nav + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("IMU " + nav), std::string::npos) << r.output;
  EXPECT_NE(test::readFile(dir + "/machine.yaml").find("IMU " + nav), std::string::npos);
  // The prior's accelerometer bias sigma is the navigation-grade file's (25 ug, at its 1 mm/s^2
  // floor), not the scenario's MEMS file's (2 mg + drift: 19.6 mm/s^2).
  const std::string prior = test::readFile(dir + "/prior.yaml");
  EXPECT_NE(prior.find("accel_bias: {value: [0, 0, 0], sigma: [0.001, 0.001, 0.001]"), std::string::npos) << prior;
}

// A simulated run also writes truth.yaml: the simulator's truth (the JSON's "truth" of every
// parameter) with the identified file's sigmas, so `estimate --machine` with either file
// differs only in the values.
TEST(CommissionCli, SimulatedRunWritesTheTruthWithTheFitsSigmasSlow) {
  const std::string dir = test::scratchDir("commission-truth");
  const auto r =
      test::runCommand(kExe + " commission --scenario " + kShort + " --out " + dir + " --json " + dir + "/p.json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("truth.yaml"), std::string::npos) << r.output;
  const fusion::MachineModel truth = io::loadMachine(dir + "/truth.yaml");
  const fusion::MachineModel fitted = io::loadMachine(dir + "/machine.yaml");
  const auto json = nlohmann::json::parse(test::readFile(dir + "/p.json"));
  int compared = 0;
  for (const auto& p : json) {
    const std::string name = p["name"];
    for (int k = 0; k < 6; ++k) {
      if (name == "mass_over_stiffness[" + std::to_string(k) + "]") {
        EXPECT_DOUBLE_EQ(truth.flex.mass_over_stiffness[k], p["truth"].get<double>()) << name;
        ++compared;
      }
      if (name == "backlash[" + std::to_string(k) + "]") {
        EXPECT_DOUBLE_EQ(truth.backlash[k], p["truth"].get<double>()) << name;
        ++compared;
      }
    }
    if (name == "time_offset") {
      EXPECT_DOUBLE_EQ(truth.imu.time_offset, p["truth"].get<double>());
      ++compared;
    }
  }
  EXPECT_EQ(compared, 13);
  EXPECT_NE(truth.flex.mass_over_stiffness, fitted.flex.mass_over_stiffness);
  EXPECT_EQ(truth.sigma.mass_over_stiffness, fitted.sigma.mass_over_stiffness);
  EXPECT_EQ(truth.sigma.backlash, fitted.sigma.backlash);
  EXPECT_EQ(truth.sigma.accel_bias, fitted.sigma.accel_bias);
}

TEST(CommissionCli, BadSensorFilesGiveOneLineNamingFileAndKey) {
  const std::string dir = test::scratchDir("commission-bad-sensor");
  const std::string bad = dir + "/bad-sensor.yaml";
  test::writeFile(bad, "name: bad\nkind: six-axis-imu\naccelerometer:\n  bias_ugg: 3\n");
  struct Case {
    std::string sensor, expected;
  };
  for (const Case& c : {Case{bad, bad + ":4: key 'accelerometer.bias_ugg': unknown key"},
                        Case{kConfig + "/sensors/kistler-8304b2.yaml",
                             "kistler-8304b2.yaml: key 'kind': --sensor needs a six-axis-imu"},
                        Case{dir + "/missing.yaml", dir + "/missing.yaml: cannot open"}}) {
    const auto r =
        test::runCommand(kExe + " commission --scenario " + kShort + " --sensor " + c.sensor + " --out " + dir);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
}

// --bootstrap N takes an integer >= 2 (the replicas' spread needs two) and a simulated run;
// anything else stops before the simulation with one line naming the option.
TEST(CommissionCli, BadBootstrapGivesOneLineNamingTheOption) {
  const std::string dir = test::scratchDir("commission-bad-bootstrap");
  struct Case {
    std::string flags, expected;
  };
  const std::string scenario = " --scenario " + kShort;
  for (const Case& c :
       {Case{scenario + " --bootstrap 0", "--bootstrap: expected an integer number of replicas >= 2"},
        Case{scenario + " --bootstrap 1", "--bootstrap: expected an integer number of replicas >= 2"},
        Case{scenario + " --bootstrap=-3", "--bootstrap: expected an integer number of replicas >= 2"},
        Case{scenario + " --bootstrap 2.5", "got '2.5'"}, Case{scenario + " --bootstrap many", "got 'many'"},
        Case{scenario + " --bootstrap 3 --exact-imu", "--bootstrap: not with --exact-imu"},
        Case{" --imu a.csv --bootstrap 3", "--bootstrap: needs --scenario"},
        Case{scenario + " --bootstrap 3 --bootstrap-iterations 0",
             "--bootstrap-iterations: expected an integer number of iterations >= 1, got '0'"},
        Case{scenario + " --bootstrap-iterations 2", "--bootstrap-iterations: needs --bootstrap N"},
        Case{scenario + " --bootstrap 3 --bootstrap-parameters center_of_mass,center_of_mas",
             "--bootstrap-parameters: unknown parameter group 'center_of_mas' (allowed: mass_over_stiffness, "},
        Case{scenario + " --bootstrap-parameters center_of_mass", "--bootstrap-parameters: needs --bootstrap N"}}) {
    const auto r = test::runCommand(kExe + " commission" + c.flags + " --out " + dir);
    EXPECT_EQ(r.exit_code, 2) << c.flags << ": " << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.flags << ": " << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << c.flags << ": " << r.output;
  }
}

// A number CLI11 refuses or a count the command would silently have replaced by its default
// (0 or less meant "not given" before) stops with one line naming the flag, exit 2.
TEST(CommissionCli, BadNumbersGiveOneLineNamingTheOption) {
  const std::string dir = test::scratchDir("commission-bad-numbers");
  struct Case {
    std::string flags, expected;
  };
  const std::string scenario = " --scenario " + kShort;
  for (const Case& c : {Case{" --imu-decimation 0", "--imu-decimation: expected an integer >= 1, got '0'"},
                        Case{" --max-iterations -3", "--max-iterations: expected an integer >= 1, got '-3'"},
                        Case{" --knot-spacing 0", "--knot-spacing: expected a spacing [s] > 0, got '0'"},
                        Case{" --knot-spacing nan", "--knot-spacing: expected a spacing [s] > 0, got 'nan'"},
                        Case{" --chunk-seconds -1", "--chunk-seconds: expected a duration [s] > 0, got '-1'"},
                        Case{" --chunk-seconds 5 --chunk-every 0", "--chunk-every: expected an integer >= 1, got '0'"},
                        Case{" --chunk-seconds 5 --chunk-every 2.5", "--chunk-every"},
                        Case{" --max-encoder-gap -1e-3", "--max-encoder-gap: expected a length [m] >= 0"},
                        Case{" --no-such-flag", "--no-such-flag"}}) {
    const auto r = test::runCommand(kExe + " commission" + scenario + c.flags + " --out " + dir);
    EXPECT_EQ(test::oneLineErrorMismatch(r, "commission", c.expected), "") << c.flags;
  }
  // --help is not an error.
  EXPECT_EQ(test::runCommand(kExe + " commission --help").exit_code, 0);
}

}  // namespace
}  // namespace hexapose
