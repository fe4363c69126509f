#include <gtest/gtest.h>

#include <algorithm>

#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kConfig = std::string(HEXAPOSE_SOURCE_DIR) + "/config";

TEST(EstimateCli, PrintsTheErrorTableAndWritesTheEstimate) {
  const std::string dir = test::scratchDir("estimate");
  const auto r =
      test::runCommand(kExe + " estimate --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* row : {"commanded (no measurement)", "encoder FK alone", "IMU strapdown alone",
                          "hexapose: IMU-seeded FK + EKF fusion", "corrector statuses: ok"}) {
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
  const auto r = test::runCommand(kExe + " estimate --sensor " + kConfig + "/sensors/kistler-8304b2.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("kistler-8304b2.yaml: key 'kind': --sensor needs a six-axis-imu"), std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace hexapose
