// `hexapose ik` / `hexapose fk` end to end, and every bad input of the foundation issue:
// each must exit non-zero with one line naming the file and line or key.
#include <gtest/gtest.h>

#include <algorithm>

#include "hexapose/io/csv.hpp"
#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";
const std::string kGeometry = kConfig + "/hexapods/machine-tool.yaml";

class KinematicsCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  test::CommandResult fk(const std::string& lengths_csv, const std::string& extra = "") {
    test::writeFile(path("lengths.csv"), lengths_csv);
    return test::runCommand(kExe + " fk --geometry " + kGeometry + " --lengths " + path("lengths.csv") + " --out " +
                            path("poses.csv") + " " + extra);
  }
  std::string dir_;
};

TEST_F(KinematicsCli, IkThenFkReproducesThePoses) {
  const auto ik =
      test::runCommand(kExe + " ik --poses " + kConfig + "/examples/move-100mm-poses.csv --out " + path("l.csv"));
  ASSERT_EQ(ik.exit_code, 0) << ik.output;
  const auto fk = test::runCommand(kExe + " fk --lengths " + path("l.csv") + " --out " + path("p.csv"));
  ASSERT_EQ(fk.exit_code, 0) << fk.output;
  const std::string poses = test::readFile(path("p.csv"));
  EXPECT_NE(poses.find("t,x,y,z,qw,qx,qy,qz,status,iterations,residual,rcond"), std::string::npos);
  EXPECT_EQ(poses.find("nan"), std::string::npos);
  const std::vector<std::string> columns = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
  const io::CsvColumns in = io::readCsvColumns(kConfig + "/examples/move-100mm-poses.csv", columns);
  const io::CsvColumns out = io::readCsvColumns(path("p.csv"), columns);
  ASSERT_EQ(in.rows(), out.rows());
  for (size_t c = 0; c < columns.size(); ++c) {
    for (size_t i = 0; i < in.rows(); ++i) EXPECT_NEAR(in.columns[c][i], out.columns[c][i], 1e-9) << columns[c] << i;
  }
  EXPECT_NEAR(out.columns[1].back(), 0.1, 1e-9);  // the move ends 100 mm along x
}

TEST_F(KinematicsCli, HelpSaysUnits) {
  const auto r = test::runCommand(kExe + " fk --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("[m]"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, MissingColumnNamesFileAndColumn) {
  const auto r = fk("t,l1,l2,l3,l4,l5\n0,0.8,0.8,0.8,0.8,0.8\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(path("lengths.csv") + ":1: missing column 'l6'"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, NonNumberNamesLine) {
  const auto r =
      fk("# comment\nt,l1,l2,l3,l4,l5,l6\n0,0.85,0.85,0.85,0.85,0.85,0.85\n0.1,0.85,abc,0.85,0.85,0.85,0.85\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("lengths.csv:4: column 'l2': expected a number, found 'abc'"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, WrongColumnCountNamesLine) {
  const auto r = fk("t,l1,l2,l3,l4,l5,l6\n0,0.85,0.85,0.85,0.85,0.85\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("lengths.csv:2: expected 7 columns"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, NonFiniteValueNamesLine) {
  const auto r = fk("t,l1,l2,l3,l4,l5,l6\n0,0.85,0.85,nan,0.85,0.85,0.85\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("lengths.csv:2: column 'l3': non-finite value 'nan'"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, EmptyFileIsAnError) {
  const auto r = fk("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("lengths.csv: empty file"), std::string::npos) << r.output;
  const auto header_only = fk("t,l1,l2,l3,l4,l5,l6\n");
  EXPECT_EQ(header_only.exit_code, 2);
  EXPECT_NE(header_only.output.find("no data rows"), std::string::npos) << header_only.output;
}

TEST_F(KinematicsCli, NonMonotonicTimeNamesLine) {
  const auto r = fk("t,l1,l2,l3,l4,l5,l6\n0.1,0.85,0.85,0.85,0.85,0.85,0.85\n0.1,0.85,0.85,0.85,0.85,0.85,0.85\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("lengths.csv:3: time 't' must increase strictly"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, UnreachableLengthsAreReportedNotMadeUp) {
  const auto r =
      fk("t,l1,l2,l3,l4,l5,l6\n0,0.8486,0.8486,0.8486,0.8486,0.8486,0.8486\n0.001,1.45,0.8486,0.8486,0.8486,0.8486,0."
         "8486\n");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("lengths.csv:3: did not converge"), std::string::npos) << r.output;
  const std::string out = test::readFile(path("poses.csv"));
  EXPECT_NE(out.find("0.001,nan,nan,nan,nan,nan,nan,nan,"), std::string::npos) << out;
}

class GeometryYaml : public KinematicsCli {
 protected:
  test::CommandResult ikWith(const std::string& yaml) {
    test::writeFile(path("g.yaml"), yaml);
    test::writeFile(path("poses.csv"), "t,x,y,z,qw,qx,qy,qz\n0,0,0,0.8,1,0,0,0\n");
    return test::runCommand(kExe + " ik --geometry " + path("g.yaml") + " --poses " + path("poses.csv"));
  }
  std::string base() { return test::readFile(kGeometry); }
};

TEST_F(GeometryYaml, UnknownKeyIsNamed) {
  const auto r = ikWith(base() + "stroke_limit: 3\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("g.yaml:25: key 'stroke_limit': unknown key"), std::string::npos) << r.output;
  std::string nested = base();
  nested.replace(nested.find("{min: 0.60"), 10, "{mni: 0.60");
  const auto n = ikWith(nested);
  EXPECT_NE(n.output.find("key 'strut_length.mni': unknown key"), std::string::npos) << n.output;
}

TEST_F(GeometryYaml, MissingKeyIsNamed) {
  std::string text = base();
  text.erase(text.find("home_pose:"), text.find("imu:") - text.find("home_pose:"));
  const auto r = ikWith(text);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing required key 'home_pose'"), std::string::npos) << r.output;
}

TEST_F(GeometryYaml, SevenJointsAreRejected) {
  std::string text = base();
  text.insert(text.find("platform_joints:"), "  - [0.1, 0.1, 0.0]\n");
  const auto r = ikWith(text);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("key 'base_joints': expected exactly 6 joints, found 7"), std::string::npos) << r.output;
}

TEST_F(GeometryYaml, NonNumberIsNamed) {
  std::string text = base();
  text.replace(text.find("max: 1.10"), 9, "max: .nan");
  const auto r = ikWith(text);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("key 'strut_length.max': expected a finite number"), std::string::npos) << r.output;
}

TEST_F(GeometryYaml, SingularGeometryIsRejected) {
  // every platform joint straight above its base joint: six parallel struts
  const auto r = ikWith(R"(name: parallel
base_joints: [[0.5, 0, 0], [0.25, 0.433, 0], [-0.25, 0.433, 0], [-0.5, 0, 0], [-0.25, -0.433, 0], [0.25, -0.433, 0]]
platform_joints: [[0.5, 0, 0], [0.25, 0.433, 0], [-0.25, 0.433, 0], [-0.5, 0, 0], [-0.25, -0.433, 0], [0.25, -0.433, 0]]
strut_length: {min: 0.5, max: 1.0}
home_pose: {position: [0, 0, 0.8], rpy_deg: [0, 0, 0]}
)");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("singular at its home pose"), std::string::npos) << r.output;
}

TEST_F(GeometryYaml, YamlSyntaxErrorNamesLine) {
  const auto r = ikWith("name: x\nbase_joints: [[1, 2\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("g.yaml:"), std::string::npos);
  EXPECT_NE(r.output.find("YAML syntax error"), std::string::npos) << r.output;
}

TEST_F(KinematicsCli, BadSeedPoseIsRejected) {
  const auto r = fk("t,l1,l2,l3,l4,l5,l6\n0,0.85,0.85,0.85,0.85,0.85,0.85\n", "--seed-pose 0,0,0.8,2,0,0,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--seed-pose: quaternion norm"), std::string::npos) << r.output;
}

// A Newton flag out of range stops with one line naming it alone (FkOptions::isValid named
// "--max-iterations/--tolerance"), and with --all, which ignored them, one line naming both.
TEST_F(KinematicsCli, BadNumbersGiveOneLineNamingTheOption) {
  struct Case {
    std::string flags, expected;
  };
  for (const Case& c : {
           Case{"--max-iterations 0", "--max-iterations: expected an integer >= 1, got '0'"},
           Case{"--max-iterations -5", "--max-iterations: expected an integer >= 1, got '-5'"},
           Case{"--max-iterations 2.5", "--max-iterations"},
           Case{"--tolerance 0", "--tolerance: expected a length [m] > 0 and finite, got '0'"},
           Case{"--tolerance nan", "--tolerance: expected a length [m] > 0 and finite, got 'nan'"},
           Case{"--tolerance inf", "--tolerance: expected a length [m] > 0 and finite, got 'inf'"},
           Case{"--all --tolerance 1e-9", "--all excludes --tolerance"},
           Case{"--all --max-iterations 5", "--all excludes --max-iterations"},
           Case{"--all --seed-pose 0,0,0.8,1,0,0,0", "--all excludes --seed-pose"},
       }) {
    const auto r = fk("t,l1,l2,l3,l4,l5,l6\n0,0.85,0.85,0.85,0.85,0.85,0.85\n", c.flags);
    EXPECT_EQ(test::oneLineErrorMismatch(r, "fk", c.expected), "") << c.flags;
  }
}

}  // namespace
}  // namespace hexapose
