// `hexapose fk-bench` and `hexapose fk --all` end to end: a tiny run writes every JSON key,
// bad names are one-line errors with exit 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";

class FkBenchCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST_F(FkBenchCli, TinyRunWritesEveryKeyForEverySolverAndScenario) {
  const auto r = test::runCommand(kExe + " fk-bench --poses 4 --rounds 1 --modes-repeats 1 --json " + path("b.json") +
                                  " --csv " + path("b.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("machine: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("build: "), std::string::npos);
  EXPECT_NE(r.output.find("scenario stress"), std::string::npos);
  EXPECT_NE(r.output.find("all assembly modes of general-hexapod"), std::string::npos);
  const auto json = nlohmann::json::parse(test::readFile(path("b.json")));
  for (const char* key : {"machine", "build", "geometry", "results", "assembly_modes"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  const auto& results = json.at("results");
  ASSERT_EQ(results.size(), 6u * 4u) << json.dump();
  int hexapose_rows = 0;
  for (const auto& row : results) {
    for (const char* key :
         {"solver", "scenario", "solves", "median_us", "p99_us", "mean_iterations", "max_iterations", "success_rate",
          "worst_position_error_m", "worst_rotation_error_rad", "worst_length_residual_m", "allocations_per_solve",
          "ratio_to_hexapose", "reported_failures", "inaccurate", "other_solutions", "silent_failures",
          "failure_statuses"}) {
      EXPECT_TRUE(row.contains(key)) << key << " in " << row.dump();
    }
    EXPECT_TRUE(row.at("failure_statuses").is_object());
    if (row.at("solver") != "hexapose") continue;
    ++hexapose_rows;
    // hexapose's own Newton is the reference (ratio 1) and never allocates (when counted).
    if (!row.at("allocations_per_solve").is_null()) {
      EXPECT_EQ(row.at("allocations_per_solve").get<double>(), 0.0);
    }
    EXPECT_EQ(row.at("ratio_to_hexapose").get<double>(), 1.0);
  }
  EXPECT_EQ(hexapose_rows, 4);
  const auto& modes = json.at("assembly_modes");
  EXPECT_TRUE(modes.at("found_home").is_boolean());
  EXPECT_GE(modes.at("modes").get<int>(), 1);
  const io::CsvColumns csv = io::readCsvColumns(path("b.csv"), {"median_us", "success_rate", "max_iterations"});
  EXPECT_EQ(csv.rows(), 24u);
}

TEST_F(FkBenchCli, SelectsSolversAndScenarios) {
  const auto r = test::runCommand(kExe +
                                  " fk-bench --poses 3 --rounds 1 --no-modes --solvers kinsol,hexapose "
                                  "--scenarios cold --json " +
                                  path("b.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto json = nlohmann::json::parse(test::readFile(path("b.json")));
  ASSERT_EQ(json.at("results").size(), 2u);
  for (const auto& row : json.at("results")) EXPECT_EQ(row.at("scenario"), "cold");
  EXPECT_FALSE(json.contains("assembly_modes"));
}

TEST_F(FkBenchCli, UnknownSolverIsAOneLineError) {
  const auto r = test::runCommand(kExe + " fk-bench --poses 2 --solvers hexapose,levmar");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown solver 'levmar'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ceres-analytic"), std::string::npos) << "lists the known names";
  EXPECT_EQ(count(r.output, "\n"), 1u) << r.output;
}

TEST_F(FkBenchCli, UnknownScenarioAndBadPosesAreErrors) {
  auto r = test::runCommand(kExe + " fk-bench --scenarios warm");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--scenarios: expected one of tracking, cold, imu, stress, got 'warm'"), std::string::npos)
      << r.output;
  r = test::runCommand(kExe + " fk-bench --poses 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("poses"), std::string::npos) << r.output;
}

// A number the bench would have taken (a negative seed wrapped to 2^64 - 1, zero timed runs of
// the mode search) or refused naming a library field or three flags at once stops with one line
// naming its flag, exit 2, before any pose is made.
TEST_F(FkBenchCli, BadNumbersGiveOneLineNamingTheOption) {
  struct Case {
    std::string flags, expected;
  };
  for (const Case& c : {
           Case{" --poses 0", "--poses: expected an integer >= 1, got '0'"},
           Case{" --poses 2.5", "--poses"},
           Case{" --seed -1", "--seed: expected a seed >= 0, got '-1'"},
           Case{" --rounds -2", "--rounds: expected an integer >= 1, got '-2'"},
           Case{" --imu-position-error nan",
                "--imu-position-error: expected a seed error [m] >= 0 and finite, got 'nan'"},
           Case{" --imu-rotation-error inf",
                "--imu-rotation-error: expected a seed error [rad] >= 0 and finite, got 'inf'"},
           Case{" --imu-rotation-error -1e-3", "--imu-rotation-error: expected a seed error [rad] >= 0"},
           Case{" --modes-repeats 0", "--modes-repeats: expected an integer >= 1, got '0'"},
           Case{" --modes-repeats -1", "--modes-repeats: expected an integer >= 1, got '-1'"},
       }) {
    // Without the check, a case runs the default 1000 poses x 5 rounds of one solver: well below a second.
    const auto r = test::runCommand(kExe + " fk-bench --solvers hexapose --scenarios tracking" + c.flags);
    EXPECT_EQ(test::oneLineErrorMismatch(r, "fk-bench", c.expected), "") << c.flags;
  }
}

TEST_F(FkBenchCli, FkAllListsTheHomePoseOfTheGeneralGeometry) {
  const std::string geometry = kConfig + "/hexapods/general.yaml";
  const Geometry g = io::loadGeometry(geometry);
  const StrutLengths l = inverseKinematics(g, g.T_b_p_home);
  char lengths[256];
  std::snprintf(lengths, sizeof lengths, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", l[0], l[1], l[2], l[3], l[4], l[5]);
  const auto r = test::runCommand(kExe + " fk --all --geometry " + geometry + " --lengths " + lengths + " --out " +
                                  path("modes.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const io::CsvColumns modes = io::readCsvColumns(
      path("modes.csv"), {"mode", "x", "y", "z", "qw", "qx", "qy", "qz", "residual", "rcond", "singular_value_ratio"});
  ASSERT_GE(modes.rows(), 1u);
  // Sorted nearest-to-home first, so mode 1 is the home pose.
  EXPECT_NEAR(modes.columns[1][0], g.T_b_p_home.p.x(), 1e-9);
  EXPECT_NEAR(modes.columns[2][0], g.T_b_p_home.p.y(), 1e-9);
  EXPECT_NEAR(modes.columns[3][0], g.T_b_p_home.p.z(), 1e-9);
  for (size_t i = 0; i < modes.rows(); ++i) {
    EXPECT_LE(modes.columns[8][i], 1e-12);
    EXPECT_GT(modes.columns[10][i], 0.0);
  }
}

TEST_F(FkBenchCli, FkAllNeedsSixLengths) {
  const auto r = test::runCommand(kExe + " fk --all --lengths 0.8,0.8,0.8,0.8,0.8");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--lengths: expected six lengths"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace hexapose
