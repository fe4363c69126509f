// The closed loop of issue 10: the plant with hexapose's corrections in its servo cycle.
#include <gtest/gtest.h>

#include <string>

#include "alloc_counter.hpp"
#include "hexapose/experiments/closed_loop.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/kinematics/inverse.hpp"

using namespace hexapose;

namespace {

/// hexapod-100mm with shorter rests (the move itself is unchanged): about 1.1 s.
sim::HexapodScenario shortMove() {
  const io::ScenarioConfig config = io::loadScenario(HEXAPOSE_SOURCE_DIR "/config/scenarios/hexapod-100mm.yaml");
  sim::HexapodScenario s = *config.hexapod;
  s.rest_before = 0.2;
  s.moves.at(0).dwell = 0.3;
  return s;
}

/// The controller's nominal machine model as runClosedLoop builds it (the drawing, with the
/// controller's sag feed-forward configuration) with every compliance parameter scaled by `factor`.
fusion::MachineModel scaledModel(const sim::HexapodScenario& s, double factor) {
  const sim::HexapodNominal d = s.nominal();
  fusion::MachineModel m = fusion::nominalMachineModel(d.platform_mass, d.platform_inertia, d.strut_stiffness,
                                                       d.strut_damping, d.encoder_backlash, d.T_p_i.p);
  m.sag = {d.sag_mass, d.sag_stiffness};
  m.flex.mass_over_stiffness *= factor;
  m.flex.inertia_over_mass *= factor;
  m.flex.damping_time *= factor;
  m.source = "scaled";
  return m;
}

double column(const experiments::TcpErrorRow& r, int k) {
  const double columns[] = {r.pos_rms_m, r.pos_max_m, r.rot_rms_rad, r.rot_max_rad, r.contour_rms_m};
  return columns[k];
}
constexpr const char* kColumnNames[] = {"pos RMS", "pos max", "rot RMS", "rot max", "contour RMS"};

}  // namespace

TEST(ClosedLoop, CorrectionsOffReproducesTheOpenLoopPlant) {
  const sim::HexapodScenario s = shortMove();
  experiments::ClosedLoopOptions o;
  o.apply_corrections = false;
  const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 11, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.open_loop.t.size(), r.closed_loop.t.size());
  double max_dp = 0.0, max_dl = 0.0;
  for (size_t i = 0; i < r.open_loop.t.size(); ++i) {
    ASSERT_EQ(r.open_loop.t[i], r.closed_loop.t[i]);
    max_dp = std::max(max_dp, (r.open_loop.T_b_p[i].p - r.closed_loop.T_b_p[i].p).norm());
    max_dl = std::max(max_dl, (r.open_loop.encoders[i] - r.closed_loop.encoders[i]).cwiseAbs().maxCoeff());
    ASSERT_EQ(r.closed_loop.corrections[i], StrutLengths::Zero());
    ASSERT_EQ(r.open_loop.T_b_p_commanded[i].p, r.closed_loop.T_b_p_commanded[i].p);
  }
  std::printf("controller in the loop, corrections off: max |dp| %.3g m, max |d encoder| %.3g m\n", max_dp, max_dl);
  // Bit for bit needs no controller at all (tests/sim/servo_hook_test.cpp). A controller makes
  // CVODE stop at every sample, which moves the trajectory by the integrator's own accuracy
  // (halving the tolerances moves it < 10 nm, tests/sim); the encoders, quantised, agree exactly.
  EXPECT_LT(max_dp, 10e-9);
  EXPECT_EQ(max_dl, 0.0);
  EXPECT_EQ(r.table.size(), 2u);
  EXPECT_NEAR(r.table[0].pos_rms_m, r.table[1].pos_rms_m, 1e-10);
  // The open-loop run is the plain plant, bit for bit.
  const sim::HexapodRunResult plain = sim::runHexapod(s, 11, 0);
  ASSERT_EQ(plain.t.size(), r.open_loop.t.size());
  for (size_t i = 0; i < plain.t.size(); ++i) {
    ASSERT_EQ(plain.T_b_p[i].p, r.open_loop.T_b_p[i].p);
    ASSERT_EQ(plain.encoders[i], r.open_loop.encoders[i]);
  }
}

TEST(ClosedLoop, CorrectedMoveBeatsTheUncorrectedOne) {
  const sim::HexapodScenario s = shortMove();
  const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 2003, {});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.table.size(), 2u);
  const auto& u = r.table[0];
  const auto& c = r.table[1];
  EXPECT_EQ(u.name, "tcp_uncorrected");
  EXPECT_EQ(c.name, "tcp_corrected");
  EXPECT_LT(c.pos_rms_m, 0.4 * u.pos_rms_m);
  EXPECT_LT(c.pos_max_m, 0.3 * u.pos_max_m);
  EXPECT_LE(c.rot_rms_rad, u.rot_rms_rad);
  EXPECT_GT(r.margins.gain_margin_db, 6.0);
  EXPECT_GT(r.margins.phase_margin_deg, 45.0);
}

TEST(ClosedLoop, WrongComplianceStaysStableAndNoWorse) {
  // The controller's compliance 30 % off (the robustness case), with its sag
  // feed-forward configured as the plant's controller is (without it the estimator would see
  // the whole ~8 um sag per strut as an error). Both uses of the model: the inertial
  // feed-forward alone (the nominal model's default), and with the static sag correction a
  // machine file turns on, made robust to a 30 % compliance error (compliance_tolerance 0.3).
  const sim::HexapodScenario s = shortMove();
  const sim::HexapodNominal d = s.nominal();
  ASSERT_GT(d.sag_mass, 0.0);
  ASSERT_GT(d.sag_stiffness, 0.0);
  for (const bool static_sag : {false, true}) {
    for (const double factor : {0.7, 1.3}) {
      experiments::ClosedLoopOptions o;
      o.machine = scaledModel(s, factor);
      o.law.static_sag_correction = static_sag;
      o.law.compliance_tolerance = 0.3;  // the requirement (the default is the model's 3 sigma)
      const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 5, o);
      ASSERT_TRUE(r.ok()) << r.message;
      const std::string label = "compliance x" + std::to_string(factor) + (static_sag ? ", static sag" : "");
      for (int k = 0; k < 5; ++k) {
        EXPECT_LE(column(r.table[1], k), column(r.table[0], k)) << kColumnNames[k] << ", " << label;
      }
      EXPECT_LT(r.table[1].pos_rms_m, 0.6 * r.table[0].pos_rms_m) << label;
      // Settled at the end: the last 0.1 s stays within 10 um of the command.
      const size_t n = r.closed_loop.t.size();
      for (size_t i = n - 100; i < n; ++i) {
        const Vec3 e = r.closed_loop.T_b_tcp[i].p - r.closed_loop.T_b_p_commanded[i].act(s.geometry.p_p_tcp);
        ASSERT_LT(e.norm(), 10e-6) << label << " at t = " << r.closed_loop.t[i];
      }
    }
  }
}

TEST(ClosedLoop, RefusesALoopBelowTheMargins) {
  const sim::HexapodScenario s = shortMove();
  experiments::ClosedLoopOptions o;
  o.law.integral_gain = 40.0;
  const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 1, o);
  EXPECT_EQ(r.status, experiments::ClosedLoopStatus::MarginsRefused);
  EXPECT_NE(r.message.find("integral_gain 40"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("gain margin"), std::string::npos) << r.message;
  EXPECT_TRUE(r.closed_loop.t.empty()) << "a refused loop must not run";
}

TEST(ClosedLoop, MachineModelWithoutComplianceIsAnError) {
  const sim::HexapodScenario s = shortMove();
  experiments::ClosedLoopOptions o;
  o.machine = scaledModel(s, 0.0);
  const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 1, o);
  EXPECT_EQ(r.status, experiments::ClosedLoopStatus::NoPlatformModel);
  EXPECT_NE(r.message.find("no strut compliance"), std::string::npos) << r.message;
}

TEST(ClosedLoop, ScenarioWithoutPlatformModelIsAnError) {
  sim::HexapodScenario s = shortMove();
  s.platform_mass = 0.0;  // the drawing gives no mass: nothing to build the feed-forward from
  const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 1, {});
  EXPECT_EQ(r.status, experiments::ClosedLoopStatus::NoPlatformModel);
  EXPECT_NE(r.message.find("has no platform model"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("hexapod-100mm"), std::string::npos) << r.message;
}

TEST(ClosedLoop, ContourErrorIsTheDistanceNormalToThePath) {
  // A commanded circle (radius 50 mm, 2 rad/s) in the x-y plane; the "true" TCP displaced by
  // 3 um radially, 7 um along the path and 5 um out of the plane: only the radial part is
  // the contour error. On a straight line the whole distance from the line counts.
  const double T = 1e-3, r = 0.05, w = 2.0;
  const Vec3 p_p_tcp(0.0, 0.0, -0.15);
  std::vector<Pose> commanded, truth, line_cmd, line_truth;
  for (int i = 0; i < 2000; ++i) {
    const double a = w * i * T;
    const Vec3 radial(std::cos(a), std::sin(a), 0.0), tangent(-std::sin(a), std::cos(a), 0.0);
    Pose c{Mat3::Identity(), Vec3(r * std::cos(a), r * std::sin(a), 0.8)};
    Pose x = c;
    x.p += 3e-6 * radial + 7e-6 * tangent + Vec3(0.0, 0.0, 5e-6);
    commanded.push_back(c);
    truth.push_back(x);
    Pose lc{Mat3::Identity(), Vec3(0.1 * i * T, 0.0, 0.8)};
    Pose lx = lc;
    lx.p += Vec3(2e-6, 3e-6, 4e-6);
    line_cmd.push_back(lc);
    line_truth.push_back(lx);
  }
  const experiments::TcpErrorRow row = experiments::tcpErrorRow("c", truth, commanded, p_p_tcp, T);
  EXPECT_NEAR(row.contour_rms_m, 3e-6, 1e-9);
  EXPECT_NEAR(row.pos_rms_m, std::sqrt(9.0 + 49.0 + 25.0) * 1e-6, 1e-12);
  EXPECT_EQ(row.contour_samples, 1998);
  const experiments::TcpErrorRow line = experiments::tcpErrorRow("l", line_truth, line_cmd, p_p_tcp, T);
  EXPECT_NEAR(line.contour_rms_m, 5e-6, 1e-12);
}

TEST(ClosedLoop, ControllerCycleAllocatesNothing) {
  // Allocations of a closed-loop run minus those of the plain plant, for two durations: a
  // controller that allocated per cycle would make the difference grow with the cycles.
  auto extraAllocations = [](double dwell) {
    sim::HexapodScenario s = shortMove();
    s.moves.at(0).dwell = dwell;
    experiments::ClosedLoopOptions o;
    o.run_open_loop = false;
    auto before = test::allocationCount();
    const sim::HexapodRunResult plain = sim::runHexapod(s, 3, 0);
    const size_t plant = test::allocationCount() - before;
    before = test::allocationCount();
    const experiments::ClosedLoopResult r = experiments::runClosedLoop(s, 3, o);
    const size_t closed = test::allocationCount() - before;
    EXPECT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(plain.t.size(), r.closed_loop.t.size());
    return static_cast<long>(closed) - static_cast<long>(plant);
  };
  const long short_run = extraAllocations(0.1);
  const long long_run = extraAllocations(0.6);  // 500 cycles more
  EXPECT_EQ(long_run, short_run);
}
