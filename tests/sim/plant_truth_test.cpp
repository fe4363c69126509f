// The simulated truth that is not the model (issue 9): per-strut stiffness and backlash, the
// CoM off the platform origin, the IMU's true mount and time offset, and the shared plant file.
#include <gtest/gtest.h>

#include <unistd.h>
#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "hexapose/io/errors.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/sim/hexapod.hpp"

using namespace hexapose;
using namespace hexapose::sim;

namespace {

HexapodAsBuilt asBuilt() {
  HexapodAsBuilt b;
  b.platform_mass = 61.8;
  b.platform_inertia = Vec3(2.12, 1.93, 3.61);
  b.p_p_cg = Vec3(0.018, -0.024, 0.035);
  b.stiffness_factor << 1.14, 0.87, 1.06, 0.92, 1.18, 0.83;
  b.damping_factor << 1.10, 0.90, 1.25, 0.80, 1.00, 1.15;
  return b;
}

HexapodScenario atRest() {
  HexapodScenario s;
  s.rest_before = 1.0;
  s.encoder = {0.0, 0.0};  // exact encoders: z = l_m - d
  s.as_built = asBuilt();
  s.zero_input_duration = 1.0;
  return s;
}

// Gravity's wrench about p's origin, in p, for mass m at CoM r: (m R^T g, r x m R^T g).
Vec6 weightWrench(const Pose& T, const Vec3& g_b, double m, const Vec3& r) {
  const Vec3 f = m * (T.R.transpose() * g_b);
  Vec6 W;
  W << f, r.cross(f);
  return W;
}

// The controller's sag feed-forward, from its nominal configuration only.
StrutLengths sagOf(const HexapodScenario& s, const Pose& T_c, const Vec3& g_b) {
  const HexapodNominal n = s.nominal();
  Mat66 J;
  inverseKinematics(s.geometry, T_c, nullptr, &J);
  Vec6 w;
  w << -n.sag_mass * (T_c.R.transpose() * g_b), Vec3::Zero();
  return Eigen::PartialPivLU<Mat66>(J.transpose()).solve(w) / n.sag_stiffness;
}

}  // namespace

TEST(PlantTruth, OffCentreCoMRestsWhereStaticsSays) {
  const HexapodScenario s = atRest();
  std::string why;
  ASSERT_TRUE(s.isValid(&why)) << why;
  const HexapodRunResult r = runHexapod(s, 3);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  Vec6 k, c;
  trueStrutProperties(s, &k, &c);
  const size_t last = r.t.size() - 1;
  const Pose& T = r.T_b_p[last];
  Mat66 J;
  const StrutLengths l = inverseKinematics(s.geometry, T, nullptr, &J);
  // Strut forces the simulated state holds (encoders exact: l_m = z + d) ...
  const StrutLengths d = sagOf(s, r.T_b_p_commanded[last], r.g_b);
  const StrutLengths F_sim = k.cwiseProduct(r.encoders[last] + d - l);
  // ... against statics: J^T F + W = 0 with the weight's moment about p's origin.
  const Vec6 W = weightWrench(T, r.g_b, s.as_built.platform_mass, s.as_built.p_p_cg);
  const StrutLengths F_statics = Eigen::PartialPivLU<Mat66>(J.transpose()).solve(-W);
  EXPECT_LT((F_sim - F_statics).cwiseAbs().maxCoeff(), 1e-3) << F_sim.transpose() << "\n" << F_statics.transpose();
  // The CoM moment is not a rounding matter: statics without it is off by far more.
  const Vec6 W_centred = weightWrench(T, r.g_b, s.as_built.platform_mass, Vec3::Zero());
  const StrutLengths F_centred = Eigen::PartialPivLU<Mat66>(J.transpose()).solve(-W_centred);
  EXPECT_GT((F_sim - F_centred).cwiseAbs().maxCoeff(), 10.0);
  // The encoders' static error is z = l + F / k_k - d with the true per-strut stiffness ...
  const StrutLengths z_model = l + F_statics.cwiseQuotient(k) - d;
  EXPECT_LT((r.encoders[last] - z_model).cwiseAbs().maxCoeff(), 1e-9);
  // ... (one nominal stiffness would be off by microns) ...
  const StrutLengths z_nominal = l + F_statics / s.nominal().strut_stiffness - d;
  EXPECT_GT((r.encoders[last] - z_nominal).cwiseAbs().maxCoeff(), 1e-6);
  // ... and the machine starts in that equilibrium: it does not ring, but it does not sit at
  // the commanded pose either (the controller's sag feed-forward assumes the nominal machine).
  for (size_t i = 0; i < r.t.size(); ++i) ASSERT_LT(poseError(r.T_b_p[0], r.T_b_p[i]).norm(), 1e-9) << i;
  EXPECT_GT(poseError(r.T_b_p_commanded[last], T).head<3>().norm(), 1e-6);
}

TEST(PlantTruth, PerStrutBacklashShowsAsHalfPlayAfterAMove) {
  HexapodScenario s = atRest();
  Vec6 play;
  play << 3.2e-6, 6.5e-6, 2.4e-6, 7.6e-6, 4.8e-6, 5.5e-6;
  s.as_built.backlash = play;
  TcpMove m;
  m.position = s.geometry.T_b_p_home.act(s.geometry.p_p_tcp) + Vec3(0.04, 0.02, 0.0);
  m.profile = {ProfileShape::JerkLimited, 1.0, 0.25, 3.0, 60.0};
  m.dwell = 1.0;
  s.moves = {m};
  s.rest_before = 0.2;
  ASSERT_TRUE(s.isValid(nullptr));
  const HexapodRunResult r = runHexapod(s, 3);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  Vec6 k, c;
  trueStrutProperties(s, &k, &c);
  const size_t last = r.t.size() - 1;
  const Pose& T = r.T_b_p[last];
  Mat66 J;
  const StrutLengths l = inverseKinematics(s.geometry, T, nullptr, &J);
  const Vec6 W = weightWrench(T, r.g_b, s.as_built.platform_mass, s.as_built.p_p_cg);
  const StrutLengths F = Eigen::PartialPivLU<Mat66>(J.transpose()).solve(-W);
  const StrutLengths d = sagOf(s, r.T_b_p_commanded[last], r.g_b);
  const StrutLengths offset = r.encoders[last] - (l + F.cwiseQuotient(k) - d);
  for (int j = 0; j < 6; ++j) {
    // The reading trails the motor by half the play, against the strut's last direction.
    const double direction = r.commanded[last][j] - r.commanded[0][j];
    ASSERT_GT(std::abs(direction), 1e-3);
    EXPECT_NEAR(offset[j], -std::copysign(0.5 * (*s.as_built.backlash)[j], direction), 1e-9) << "strut " << j + 1;
  }
}

TEST(PlantTruth, ImuTimeOffsetDelaysTheImuOnly) {
  // A run whose IMU lags by tau equals, in its IMU, a run without lag whose whole motion
  // starts tau later (the machine rests before the move, so shifting the rest shifts time).
  HexapodScenario a = atRest();
  a.rest_before = 0.3;
  TcpMove m;
  m.position = a.geometry.T_b_p_home.act(a.geometry.p_p_tcp) + Vec3(0.03, 0.0, 0.01);
  m.rpy = Vec3(0.01, 0.0, 0.0);
  m.profile = {ProfileShape::JerkLimited, 1.0, 0.25, 3.0, 60.0};
  m.dwell = 0.3;
  a.moves = {m};
  const double tau = 0.4e-3;
  HexapodScenario lagged = a, shifted = a;
  lagged.as_built.imu_time_offset = tau;
  shifted.rest_before += tau;
  ASSERT_TRUE(lagged.isValid(nullptr) && shifted.isValid(nullptr));
  const HexapodRunResult r0 = runHexapod(a, 3), rl = runHexapod(lagged, 3), rs = runHexapod(shifted, 3);
  ASSERT_TRUE(r0.summary.ok() && rl.summary.ok() && rs.summary.ok());
  double d_shift = 0.0, d_none = 0.0, d_w = 0.0;
  for (size_t i = 0; i < rl.t.size(); ++i) {
    d_shift = std::max(d_shift, (rl.imu_exact[i].f_i - rs.imu_exact[i].f_i).norm());
    d_w = std::max(d_w, (rl.imu_exact[i].w_i - rs.imu_exact[i].w_i).norm());
    d_none = std::max(d_none, (rl.imu_exact[i].f_i - r0.imu_exact[i].f_i).norm());
    ASSERT_EQ(rl.imu_exact[i].t, r0.t[i]);  // stamped with the encoders' clock
  }
  EXPECT_LT(d_shift, 1e-4);  // the integration bound (hexapod_test's tolerance halving)
  EXPECT_LT(d_w, 1e-6);
  EXPECT_GT(d_none, 1e-2);
  // The truth and the encoders do not see the IMU's clock.
  double dp = 0.0;
  for (size_t i = 0; i < rl.t.size(); ++i) dp = std::max(dp, (rl.T_b_p[i].p - r0.T_b_p[i].p).norm());
  EXPECT_LT(dp, 1e-9);  // not bit for bit: CVODE's first step size depends on the first output time
}

TEST(PlantTruth, ImuMountErrorShowsAtRest) {
  HexapodScenario s = atRest();
  s.as_built = {};
  s.as_built.imu_mount_rotation = Vec3(1.4e-3, -2.1e-3, 0.9e-3);
  s.as_built.imu_lever_arm_error = Vec3(1.6e-3, -2.2e-3, 1.1e-3);
  s.rest_before = 0.1;
  const HexapodRunResult r = runHexapod(s, 3);
  ASSERT_TRUE(r.summary.ok());
  const Mat3 R_b_i = s.geometry.T_b_p_home.R * s.geometry.T_p_i.R * expSO3(s.as_built.imu_mount_rotation);
  EXPECT_LT((r.imu_exact.back().f_i - R_b_i.transpose() * (-r.g_b)).norm(), 1e-8);
  const Mat3 R_b_i_nominal = s.geometry.T_b_p_home.R * s.geometry.T_p_i.R;
  EXPECT_GT((r.imu_exact.back().f_i - R_b_i_nominal.transpose() * (-r.g_b)).norm(), 1e-2);
}

// ---- the shared plant file -------------------------------------------------------------

namespace {

namespace fs = std::filesystem;

struct PlantFiles {
  fs::path dir;
  explicit PlantFiles(const std::string& tag) {
    dir = fs::temp_directory_path() / ("hexapose-plant-test-" + tag + "-" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  ~PlantFiles() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

const std::string kSource = HEXAPOSE_SOURCE_DIR;

const std::string kAsBuilt =
    "  p_p_cg_m: [0.01, 0.0, 0.02]\n  strut_stiffness_factors: [1.1, 0.9, 1.0, 1.0, 1.2, 0.8]\n";

std::string plantText(const std::string& as_built = kAsBuilt, const std::string& mass = "60.0") {
  return "name: test-machine\nkind: hexapod-machine\ngeometry: " + kSource +
         "/config/hexapods/machine-tool.yaml\n"
         "nominal:\n  mass_kg: " +
         mass +
         "\n  inertia_kg_m2: [2.0, 2.0, 3.5]\n  mode_hz: 40.0\n  damping_ratio: 0.03\n"
         "  encoder: {resolution_m: 1.0e-6, backlash_m: 5.0e-6}\n"
         "as_built:\n" +
         as_built;
}

std::string scenarioText(const std::string& plant_path, const std::string& extra = "") {
  return "name: t\nkind: hexapod\nsensor: " + kSource + "/config/sensors/mems-industrial.yaml\nplant: " + plant_path +
         "\nrest_before_s: 0.1\n" + extra;
}

std::string loadError(const std::string& path) {
  try {
    io::loadScenario(path);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PlantFile, ShippedScenariosShareTheMachine) {
  const io::ScenarioConfig c = io::loadScenario(kSource + "/config/scenarios/hexapod-100mm.yaml");
  ASSERT_TRUE(c.hexapod);
  EXPECT_NE(c.plant_path.find("machines/machine-tool.yaml"), std::string::npos);
  const HexapodScenario& s = *c.hexapod;
  EXPECT_EQ(s.platform_mass, 60.0);  // nominal
  EXPECT_EQ(s.nominal().sag_mass, 60.0);
  EXPECT_EQ(s.as_built.platform_mass, 61.8);  // truth
  EXPECT_GT(s.as_built.p_p_cg.norm(), 0.01);
  EXPECT_LE((s.as_built.stiffness_factor.array() - 1.0).abs().maxCoeff(), 0.2);
  ASSERT_TRUE(s.as_built.backlash);
  EXPECT_GE(s.as_built.backlash->minCoeff(), 2e-6);
  EXPECT_LE(s.as_built.backlash->maxCoeff(), 8e-6);
  EXPECT_GT(s.as_built.imu_time_offset, 0.2e-3);
  EXPECT_LT(s.as_built.imu_time_offset, 0.5e-3);
}

TEST(PlantFile, ReadsNominalAndAsBuilt) {
  PlantFiles f("ok");
  const std::string plant = f.write("plant.yaml", plantText(kAsBuilt + "  imu_time_offset_s: 3.0e-4\n"));
  const io::ScenarioConfig c = io::loadScenario(f.write("s.yaml", scenarioText(plant)));
  ASSERT_TRUE(c.hexapod);
  EXPECT_EQ(c.hexapod->as_built.p_p_cg, Vec3(0.01, 0.0, 0.02));
  EXPECT_EQ(c.hexapod->as_built.stiffness_factor[4], 1.2);
  EXPECT_EQ(c.hexapod->as_built.imu_time_offset, 3.0e-4);
  EXPECT_EQ(c.hexapod->encoder.backlash, 5.0e-6);
  EXPECT_FALSE(c.hexapod->as_built.backlash);
}

TEST(PlantFile, BadKeysNameTheFileLineAndKey) {
  PlantFiles f("bad");
  struct Case {
    std::string plant, scenario_extra, expect;
  };
  const std::vector<Case> cases = {
      {plantText("  stifness_factors: [1, 1, 1, 1, 1, 1]\n"), "", "stifness_factors"},
      {plantText("  strut_stiffness_factors: [1, 1, 1]\n"), "", "as_built.strut_stiffness_factors"},
      {plantText("  backlash_m: [1e-6, 1e-6, -1e-6, 1e-6, 1e-6, 1e-6]\n"), "", "as_built.backlash_m"},
      {plantText("  imu_time_offset_s: -1.0e-4\n"), "", "as_built.imu_time_offset_s"},
      {plantText("  imu_time_offset_s: 5.0e-3\n"), "", "one sample period"},
      {plantText("  p_p_cg_m: [2.0, 0.0, 0.0]\n"), "", "as_built.p_p_cg_m"},
      {plantText(kAsBuilt, "-3"), "", "nominal.mass_kg"},
      {plantText(), "platform: {mass_kg: 60}\n", "platform"},
      {plantText(), "geometry: x.yaml\n", "geometry"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string plant = f.write("plant" + std::to_string(i) + ".yaml", cases[i].plant);
    const std::string msg =
        loadError(f.write("s" + std::to_string(i) + ".yaml", scenarioText(plant, cases[i].scenario_extra)));
    EXPECT_NE(msg.find(cases[i].expect), std::string::npos) << i << ": " << msg;
    EXPECT_NE(msg.find(".yaml:"), std::string::npos) << i << ": " << msg;  // file:line
  }
  // A wrong kind names the plant file itself.
  std::string text = plantText();
  text.replace(text.find("hexapod-machine"), 15, "hexapod");
  const std::string plant = f.write("kind.yaml", text);
  const std::string msg = loadError(f.write("k.yaml", scenarioText(plant)));
  EXPECT_NE(msg.find("kind.yaml:2"), std::string::npos) << msg;
}

TEST(PlantFile, ToolForceIsReadAndBadLinesNameTheirKey) {
  PlantFiles f("tool-force");
  const std::string plant = f.write("plant.yaml", plantText());
  const io::ScenarioConfig c = io::loadScenario(
      f.write("s.yaml", scenarioText(plant, "tool_force:\n  - {frequency_hz: 40.0, force_n: [25.0, 0.0, -5.0]}\n")));
  ASSERT_TRUE(c.hexapod);
  ASSERT_EQ(c.hexapod->tool_force.size(), 1u);
  EXPECT_EQ(c.hexapod->tool_force[0].frequency_hz, 40.0);
  EXPECT_EQ(c.hexapod->tool_force[0].force_b, Vec3(25.0, 0.0, -5.0));
  const std::string nyquist =
      loadError(f.write("n.yaml", scenarioText(plant, "tool_force:\n  - {frequency_hz: 600.0, force_n: [1, 0, 0]}\n")));
  EXPECT_NE(nyquist.find("frequency_hz"), std::string::npos) << nyquist;
  EXPECT_NE(nyquist.find("Nyquist"), std::string::npos) << nyquist;
  const std::string size =
      loadError(f.write("z.yaml", scenarioText(plant, "tool_force:\n  - {frequency_hz: 40.0, force_n: [1, 0]}\n")));
  EXPECT_NE(size.find("force_n"), std::string::npos) << size;
  const std::string key =
      loadError(f.write("k.yaml", scenarioText(plant, "tool_force:\n  - {frequency_hz: 40.0, force: [1, 0, 0]}\n")));
  EXPECT_NE(key.find("unknown key"), std::string::npos) << key;
}
