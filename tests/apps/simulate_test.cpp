// hexapose simulate / allan from the command line: outputs per conventions.md, one final
// line when not on a terminal, and one clear error per bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "run_command.hpp"

namespace hexapose {
namespace {

const std::string kExe = HEXAPOSE_EXE;
const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
  return s;
}

/// A copy of a shipped scenario in `dir` with its relative paths made absolute, edited.
std::string scenarioCopy(const std::string& dir, const std::string& name, const std::string& from = "",
                         const std::string& to = "") {
  std::string text = test::readFile(kConfig + "/scenarios/" + name + ".yaml");
  text = replaceAll(text, "../sensors/", kConfig + "/sensors/");
  text = replaceAll(text, "../hexapods/", kConfig + "/hexapods/");
  text = replaceAll(text, "../machines/", kConfig + "/machines/");
  if (!from.empty()) {
    EXPECT_NE(text.find(from), std::string::npos) << from;
    text = replaceAll(text, from, to);
  }
  const std::string path = dir + "/" + name + "-edited.yaml";
  test::writeFile(path, text);
  return path;
}

std::string firstDataHeader(const std::string& path) {
  const std::string text = test::readFile(path);
  size_t p = 0;
  while (p < text.size() && text[p] == '#') p = text.find('\n', p) + 1;
  return text.substr(p, text.find('\n', p) - p);
}

TEST(SimulateCli, StrutTestBedWritesEveryFileAndOneLine) {
  const std::string dir = test::scratchDir("simulate-strut");
  const auto r = test::runCommand(kExe + " simulate --scenario " + kConfig + "/scenarios/strut-100mm.yaml --out " +
                                  dir + " --runs 2 --seed 9");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;  // not a terminal: no bar
  EXPECT_NE(r.output.find("2 runs"), std::string::npos) << r.output;
  EXPECT_EQ(firstDataHeader(dir + "/zero-input.csv"), "t,a,volts");
  EXPECT_EQ(firstDataHeader(dir + "/run-01/accel.csv"), "t,a,volts");
  EXPECT_EQ(firstDataHeader(dir + "/run-01/motion-truth.csv"), "t,a,v,x");
  EXPECT_EQ(firstDataHeader(dir + "/run-02/encoder.csv"), "t,x");
  EXPECT_EQ(firstDataHeader(dir + "/run-02/commanded.csv"), "t,x");
  EXPECT_TRUE(std::filesystem::exists(dir + "/scenario.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/sensor.yaml"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/run-03"));
  // 2 h at 1 sample/s.
  const std::string zero = test::readFile(dir + "/zero-input.csv");
  EXPECT_EQ(std::count(zero.begin(), zero.end(), '\n'), 7201 + 2);
  // Same seed, same data.
  const std::string again = test::scratchDir("simulate-strut-again");
  ASSERT_EQ(test::runCommand(kExe + " simulate --scenario " + kConfig + "/scenarios/strut-100mm.yaml --out " + again +
                             " --runs 1 --seed 9")
                .exit_code,
            0);
  EXPECT_EQ(test::readFile(dir + "/run-01/accel.csv"), test::readFile(again + "/run-01/accel.csv"));
}

TEST(SimulateCli, HexapodWritesPosesLengthsAndImu) {
  const std::string dir = test::scratchDir("simulate-hexapod");
  const auto r = test::runCommand(kExe + " simulate --scenario " + kConfig + "/scenarios/hexapod-100mm.yaml --out " +
                                  dir + " --all-files");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"truth.csv", "tcp.csv"}) {
    EXPECT_EQ(firstDataHeader(dir + "/run-01/" + f), "t,x,y,z,qw,qx,qy,qz") << f;
  }
  for (const char* f : {"commanded.csv", "encoders.csv", "lengths.csv"}) {
    EXPECT_EQ(firstDataHeader(dir + "/run-01/" + f), "t,l1,l2,l3,l4,l5,l6") << f;
  }
  EXPECT_EQ(firstDataHeader(dir + "/run-01/imu.csv"), "t,ax,ay,az,wx,wy,wz");
  EXPECT_EQ(firstDataHeader(dir + "/zero-input.csv"), "t,ax,ay,az,wx,wy,wz");
  EXPECT_TRUE(std::filesystem::exists(dir + "/geometry.yaml"));
  // The Allan command reads the static record back.
  const auto a = test::runCommand(kExe + " allan --imu " + dir + "/zero-input.csv --out " + dir + "/allan.csv");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  EXPECT_NE(a.output.find("wz"), std::string::npos);
  EXPECT_EQ(firstDataHeader(dir + "/allan.csv"), "tau,ax,ay,az,wx,wy,wz,clusters");
}

struct BadInput {
  const char* scenario;
  const char* from;
  const char* to;
  const char* expected;  // in the one-line error
};

TEST(SimulateCli, BadInputsGiveOneClearError) {
  const std::string dir = test::scratchDir("simulate-bad");
  // A sensor file with a negative density.
  std::string sensor = test::readFile(kConfig + "/sensors/kistler-8304b2.yaml");
  sensor = replaceAll(sensor, "noise_density_ug_per_rtHz: 8.1", "noise_density_ug_per_rtHz: -8.1");
  test::writeFile(dir + "/negative.yaml", sensor);
  const BadInput cases[] = {
      {"strut-100mm", "carriage: {mass_kg", "carriage: {mas_kg", "key 'carriage.mas_kg': unknown key"},
      {"strut-100mm", "rest_before_s:", "rest_befor_s:", "key 'rest_befor_s': unknown key"},
      {"strut-100mm", "sample_rate_hz: 1000", "sample_rate_hz: 500", "below twice the accelerometer's band limit"},
      {"strut-100mm", "distance_m: 0.100", "distance_m: 0.500", "leaves the stroke"},
      {"hexapod-100mm", "offset_m: [0.100, 0.0, 0.0]", "offset_m: [0.0, 0.0, 0.5]", "outside the stroke"},
      // The platform now lives in the shared plant file (its bad keys: tests/sim/plant_truth_test.cpp).
      {"hexapod-100mm", "power_on_s: 7200", "platform: {mass_kg: 60.0}\npower_on_s: 7200",
       "key 'platform': give either `plant:`"},
  };
  for (const BadInput& c : cases) {
    const std::string path = scenarioCopy(dir, c.scenario, c.from, c.to);
    const auto r = test::runCommand(kExe + " simulate --scenario " + path + " --out " + dir + "/out");
    EXPECT_EQ(r.exit_code, 2) << c.expected << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  const auto neg = test::runCommand(
      kExe + " simulate --scenario " +
      scenarioCopy(dir, "strut-100mm", kConfig + "/sensors/kistler-8304b2.yaml", dir + "/negative.yaml") + " --out " +
      dir + "/out");
  EXPECT_EQ(neg.exit_code, 2) << neg.output;
  EXPECT_NE(neg.output.find("negative.yaml"), std::string::npos) << neg.output;
  EXPECT_NE(neg.output.find("key 'accelerometer.noise_density_ug_per_rtHz': must be >= 0"), std::string::npos)
      << neg.output;
  const auto missing = test::runCommand(kExe + " allan --imu " + dir + "/negative.yaml");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
}

}  // namespace
}  // namespace hexapose
