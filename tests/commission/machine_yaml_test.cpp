// machine.yaml: a model written and read back is bit-identical; bad files fail with one
// message naming the file, line and key.
#include "hexapose/io/machine_yaml.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "hexapose/io/errors.hpp"

using namespace hexapose;

namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/hexapose_machine_" + std::to_string(::getpid()) + "_" + name;
}

fusion::MachineModel sampleModel() {
  fusion::MachineModel m =
      fusion::nominalMachineModel(60.0, Vec3(2.1, 2.3, 3.7), 1.47e7, 3000.0, 5e-6, Vec3(0.01, -0.02, 0.05));
  // Values that are not round in decimal, so a lossy writer would show.
  for (int k = 0; k < 6; ++k) {
    m.flex.mass_over_stiffness[k] *= 1.0 + 0.1 * k / 3.0;
    m.backlash[k] = 1e-6 * (3.0 + k / 7.0);
  }
  m.flex.p_p_cg = Vec3(0.011, -0.0037, 0.029);
  m.imu.accel_bias = Vec3(1e-3 / 3.0, -2e-4, 7e-5);
  m.imu.gyro_bias = Vec3(1e-5, -3e-6 / 7.0, 2e-6);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      m.imu.accel_scale_misalignment(r, c) = 1e-4 * (r * 3 + c + 1) / 3.0;  // not symmetric: checks the order
      m.imu.gyro_scale_misalignment(r, c) = -1e-4 * (r + 2 * c + 1) / 7.0;
      m.sigma.accel_scale_misalignment(r, c) = 1e-5 * (r + 1);
      m.sigma.gyro_scale_misalignment(r, c) = 2e-5 * (c + 1);
    }
  m.imu.mount_rotation = Vec3(1e-3, -2e-3, 0.5e-3);
  m.imu.time_offset = 1.234567e-4;
  m.sigma.accel_bias.setConstant(2e-4);
  m.sigma.gyro_bias.setConstant(5e-6);
  m.sigma.time_offset = 1.1e-6;
  return m;
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream(path) << text;
  return path;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string errorOf(const std::string& path) {
  try {
    io::loadMachine(path);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

/// The saved sample with one line replaced (the line that starts with `key`).
std::string withLine(const std::string& key, const std::string& line) {
  const std::string path = tempPath("base.yaml");
  io::saveMachine(path, sampleModel(), "test");
  std::istringstream in(readText(path));
  std::string out;
  for (std::string l; std::getline(in, l);) out += (l.rfind(key, 0) == 0 ? line : l) + "\n";
  std::remove(path.c_str());
  return out;
}

}  // namespace

TEST(MachineYaml, RoundTripIsExact) {
  const fusion::MachineModel m = sampleModel();
  const std::string path = tempPath("roundtrip.yaml");
  io::saveMachine(path, m, "identified by a test\nsecond line");
  const fusion::MachineModel r = io::loadMachine(path);
  EXPECT_EQ(r.flex.mass_over_stiffness, m.flex.mass_over_stiffness);
  EXPECT_EQ(r.flex.inertia_over_mass, m.flex.inertia_over_mass);
  EXPECT_EQ(r.flex.p_p_cg, m.flex.p_p_cg);
  EXPECT_EQ(r.flex.damping_time, m.flex.damping_time);
  EXPECT_EQ(r.backlash, m.backlash);
  EXPECT_EQ(r.imu.accel_bias, m.imu.accel_bias);
  EXPECT_EQ(r.imu.accel_scale_misalignment, m.imu.accel_scale_misalignment);
  EXPECT_EQ(r.imu.gyro_bias, m.imu.gyro_bias);
  EXPECT_EQ(r.imu.gyro_scale_misalignment, m.imu.gyro_scale_misalignment);
  EXPECT_EQ(r.imu.mount_rotation, m.imu.mount_rotation);
  EXPECT_EQ(r.imu.lever_arm, m.imu.lever_arm);
  EXPECT_EQ(r.imu.time_offset, m.imu.time_offset);
  EXPECT_EQ(r.sag.mass, m.sag.mass);
  EXPECT_EQ(r.sag.stiffness, m.sag.stiffness);
  EXPECT_EQ(r.sigma.mass_over_stiffness, m.sigma.mass_over_stiffness);
  EXPECT_EQ(r.sigma.inertia_over_mass, m.sigma.inertia_over_mass);
  EXPECT_EQ(r.sigma.p_p_cg, m.sigma.p_p_cg);
  EXPECT_EQ(r.sigma.damping_time, m.sigma.damping_time);
  EXPECT_EQ(r.sigma.backlash, m.sigma.backlash);
  EXPECT_EQ(r.sigma.accel_bias, m.sigma.accel_bias);
  EXPECT_EQ(r.sigma.accel_scale_misalignment, m.sigma.accel_scale_misalignment);
  EXPECT_EQ(r.sigma.gyro_bias, m.sigma.gyro_bias);
  EXPECT_EQ(r.sigma.gyro_scale_misalignment, m.sigma.gyro_scale_misalignment);
  EXPECT_EQ(r.sigma.mount_rotation, m.sigma.mount_rotation);
  EXPECT_EQ(r.sigma.lever_arm, m.sigma.lever_arm);
  EXPECT_EQ(r.sigma.time_offset, m.sigma.time_offset);
  EXPECT_EQ(r.source, path);
  const std::string text = readText(path);
  EXPECT_EQ(text.rfind("# identified by a test\n# second line\n", 0), 0u);
  // Row-major in the file: the first row of S_a is 1e-4 * [1 2 3] / 3.
  EXPECT_NE(text.find("accel_scale_misalignment: {value: [3.3333333333333335e-05, 6.666666666666667e-05, 0.0001,"),
            std::string::npos)
      << text;
  std::remove(path.c_str());
}

TEST(MachineYaml, BadFilesNameFileLineAndKey) {
  {
    const std::string p = writeText("unknown.yaml", withLine("backlash",
                                                             "backlesh: {value: [0,0,0,0,0,0], sigma: "
                                                             "[0,0,0,0,0,0], unit: \"m\"}"));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find(p + ":"), std::string::npos) << e;
    EXPECT_NE(e.find("backlesh"), std::string::npos) << e;
    EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
    std::remove(p.c_str());
  }
  {
    const std::string p = writeText("unit.yaml", withLine("backlash",
                                                          "backlash: {value: [0,0,0,0,0,0], sigma: "
                                                          "[0,0,0,0,0,0], unit: \"um\"}"));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find("key 'backlash.unit'"), std::string::npos) << e;
    EXPECT_NE(e.find("expected 'm'"), std::string::npos) << e;
    std::remove(p.c_str());
  }
  {
    const std::string p = writeText("size.yaml", withLine("backlash",
                                                          "backlash: {value: [0,0,0,0,0], sigma: "
                                                          "[0,0,0,0,0,0], unit: \"m\"}"));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find("key 'backlash.value'"), std::string::npos) << e;
    EXPECT_NE(e.find("expected 6 numbers"), std::string::npos) << e;
    std::remove(p.c_str());
  }
  {
    const std::string p = writeText("nan.yaml", withLine("time_offset",
                                                         "time_offset: {value: .nan, sigma: 1e-6, "
                                                         "unit: \"s\"}"));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find("key 'time_offset.value'"), std::string::npos) << e;
    EXPECT_NE(e.find("finite"), std::string::npos) << e;
    std::remove(p.c_str());
  }
  {
    const std::string p = writeText("negative.yaml", withLine("backlash",
                                                              "backlash: {value: [0,0,0,-1e-6,0,0], "
                                                              "sigma: [0,0,0,0,0,0], unit: \"m\"}"));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find("key 'backlash'"), std::string::npos) << e;
    EXPECT_NE(e.find(">= 0"), std::string::npos) << e;
    std::remove(p.c_str());
  }
  {
    const std::string p = writeText("missing.yaml", withLine("gyro_bias", ""));
    const std::string e = errorOf(p);
    EXPECT_NE(e.find("missing required key 'gyro_bias'"), std::string::npos) << e;
    std::remove(p.c_str());
  }
  EXPECT_NE(errorOf("/nonexistent/machine.yaml").find("/nonexistent/machine.yaml: cannot open"), std::string::npos);
}

// The encoders' data-sheet resolution: optional (files written before it have none), carried
// exactly, and a wrong unit or a value <= 0 names its key.
TEST(MachineYaml, EncoderResolutionIsOptionalExactAndChecked) {
  fusion::MachineModel m = sampleModel();
  m.encoder_resolution = 1e-6 / 3.0;
  const std::string path = tempPath("resolution.yaml");
  io::saveMachine(path, m, "test");
  EXPECT_EQ(io::loadMachine(path).encoder_resolution, m.encoder_resolution);
  std::remove(path.c_str());

  const std::string older = writeText("older.yaml", withLine("encoder_resolution", ""));
  EXPECT_EQ(io::loadMachine(older).encoder_resolution, 0.0);  // sampleModel states none: not written
  std::remove(older.c_str());
  for (const auto& [line, what] :
       {std::pair<std::string, std::string>{"encoder_resolution: {value: 1e-6, unit: \"um\"}",
                                            "key 'encoder_resolution.unit'"},
        {"encoder_resolution: {value: 0, unit: \"m\"}", "key 'encoder_resolution.value'"},
        {"encoder_resolution: {value: .nan, unit: \"m\"}", "key 'encoder_resolution.value'"},
        {"encoder_resolution: {value: 1e-6, sigma: 0, unit: \"m\"}", "sigma"}}) {
    const std::string p = writeText("bad_resolution.yaml", withLine("#", "") + line + "\n");
    const std::string e = errorOf(p);
    EXPECT_NE(e.find(p + ":"), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
    std::remove(p.c_str());
  }
}
