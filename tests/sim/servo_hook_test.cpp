// The plant's servo-cycle hook (issue 10) and the open-loop plant it must leave unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/sim/hexapod.hpp"

using namespace hexapose;
using namespace hexapose::sim;

namespace {

// A 60 mm move along x and y with a 1 degree roll, then a pure 1 degree yaw, with backlash
// and quantisation: the scenario whose open-loop outputs were recorded before the hook existed.
HexapodScenario goldenScenario() {
  HexapodScenario s;
  s.rest_before = 0.2;
  const Vec3 home = s.geometry.T_b_p_home.act(s.geometry.p_p_tcp);
  TcpMove a;
  a.position = home + Vec3(0.05, 0.03, 0.0);
  a.rpy = Vec3(0.0175, 0.0, 0.0);
  a.profile = {ProfileShape::JerkLimited, 1.0, 0.25, 3.0, 60.0};
  a.dwell = 0.2;
  TcpMove b = a;
  b.rpy = Vec3(0.0175, 0.0, 0.0175);
  b.profile = {ProfileShape::Quintic, 0.3, 0.25, 3.0, 60.0};
  b.dwell = 0.2;
  s.moves = {a, b};
  s.encoder.backlash = 5e-6;
  s.encoder.resolution = 1e-6;
  s.integrator = {IntegratorMethod::Adams, 1e-7, 1e-9, 0.0};
  s.zero_input_duration = 1.0;
  return s;
}

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void add(const double* p, size_t n) {
    const auto* b = reinterpret_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n * sizeof(double); ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
};

uint64_t hashRun(const HexapodRunResult& r) {
  Fnv f;
  for (size_t i = 0; i < r.t.size(); ++i) {
    f.add(&r.t[i], 1);
    f.add(r.T_b_p[i].R.data(), 9);
    f.add(r.T_b_p[i].p.data(), 3);
    f.add(r.T_b_p_commanded[i].p.data(), 3);
    f.add(r.commanded[i].data(), 6);
    f.add(r.lengths[i].data(), 6);
    f.add(r.encoders[i].data(), 6);
    f.add(r.imu_exact[i].f_i.data(), 3);
    f.add(r.imu_exact[i].w_i.data(), 3);
    f.add(r.imu[i].f_i.data(), 3);
    f.add(r.imu[i].w_i.data(), 3);
  }
  return f.h;
}

}  // namespace

// A controller that returns a constant correction from one cycle on.
class StepController : public ServoController {
 public:
  StepController(size_t from, const StrutLengths& c) : from_(from), c_(c) {}
  void cycle(const ServoCycle& in, StrutLengths* correction) noexcept override {
    ++calls;
    if (in.index >= from_) *correction = c_;
  }
  size_t calls = 0;

 private:
  size_t from_;
  StrutLengths c_;
};

TEST(ServoHook, OpenLoopIsBitForBitThePlantBeforeTheHook) {
  // Recorded with the plant of commit c6b7377 (before the hook): every sample of truth,
  // command, lengths, encoders and IMU hashed (FNV-1a over the bytes), and a few values.
  // Re-recorded after the Lie core (f6850ef) replaced the plant's SO(3) Exp: its rounding
  // changed CVODE's step sequence (3044 -> 2943 steps), moving the truth by 2e-11 m (within the
  // integration tolerance) and the exact specific force at the midpoint by 1e-5 m/s^2; the
  // encoder reading is bit-identical. The hook itself is unchanged.
  const HexapodScenario s = goldenScenario();
  std::string why;
  ASSERT_TRUE(s.isValid(&why)) << why;
  const HexapodRunResult r = runHexapod(s, 7);
  ASSERT_TRUE(r.summary.ok()) << r.summary.message;
  ASSERT_EQ(r.t.size(), 1267u);
  const size_t m = r.t.size() / 2;
  EXPECT_EQ(r.T_b_p[m].p.x(), 0x1.999a5eb0ca45p-5);
  EXPECT_EQ(r.T_b_p[m].p.y(), 0x1.c084b7df6e8f9p-6);
  EXPECT_EQ(r.T_b_p[m].p.z(), 0x1.999695e28d99bp-1);
  EXPECT_EQ(r.encoders[m][0], 0x1.a80cdb9dc6bdfp-1);
  EXPECT_EQ(r.imu_exact[m].f_i.x(), -0x1.a1e46434e5903p-6);
  EXPECT_EQ(r.summary.integrator_steps, 2943);
  EXPECT_EQ(r.summary.rhs_evaluations, 5544);
  EXPECT_EQ(hashRun(r), 0xecb59cdc2a6dccdfull);
  ASSERT_EQ(r.corrections.size(), r.t.size());
  for (const StrutLengths& c : r.corrections) ASSERT_TRUE(c.isZero(0.0));
}

TEST(ServoHook, ZeroCorrectionIsTheOpenLoopPlantToIntegratorPrecision) {
  // Closed loop stops CVODE at every sample, so the steps differ from open loop: not bit for
  // bit, but within the integration error (the tolerance-halving bound of hexapod_test: 10 nm).
  const HexapodScenario s = goldenScenario();
  StepController zero(0, StrutLengths::Zero());
  const HexapodRunResult open = runHexapod(s, 7), closed = runHexapod(s, 7, 0, &zero);
  ASSERT_TRUE(open.summary.ok() && closed.summary.ok()) << closed.summary.message;
  ASSERT_EQ(closed.t.size(), open.t.size());
  EXPECT_EQ(zero.calls, open.t.size());
  double dp = 0.0;
  for (size_t i = 0; i < open.t.size(); ++i) dp = std::max(dp, (open.T_b_p[i].p - closed.T_b_p[i].p).norm());
  EXPECT_LT(dp, 1e-8);
  EXPECT_GT(closed.summary.integrator_steps, open.summary.integrator_steps);  // the stops are real
}

TEST(ServoHook, CorrectionActsFromTheNextCycleAndNeverReachesBack) {
  const HexapodScenario s = goldenScenario();
  const size_t i0 = 500;
  StrutLengths c;
  c << 2e-6, -1e-6, 3e-6, 0.0, -2e-6, 1e-6;
  StepController zero(0, StrutLengths::Zero()), step(i0, c);
  const HexapodRunResult a = runHexapod(s, 7, 0, &zero), b = runHexapod(s, 7, 0, &step);
  ASSERT_TRUE(a.summary.ok() && b.summary.ok());
  // One-sample delay: returned at cycle i0, tracked from cycle i0 + 1 on.
  for (size_t i = 0; i < b.t.size(); ++i) {
    const StrutLengths expected = i > i0 ? c : StrutLengths::Zero();
    ASSERT_EQ(b.corrections[i], expected) << i;
    ASSERT_LE((b.commanded[i] - a.commanded[i] - expected).cwiseAbs().maxCoeff(), 1e-15) << i;  // ~1 m: rounding
  }
  // Up to and including t_i0+1 the state is bit for bit the zero-correction one: the stop at
  // every sample keeps the new set-point out of [t_i0, t_i0+1].
  for (size_t i = 0; i <= i0 + 1; ++i) {
    ASSERT_EQ(a.T_b_p[i].p, b.T_b_p[i].p) << i;
    ASSERT_EQ(a.T_b_p[i].R, b.T_b_p[i].R) << i;
  }
  // ... and the IMU at t_i0+1 already feels the new set-point (its derivative jumps there).
  EXPECT_NE(a.imu_exact[i0 + 1].f_i, b.imu_exact[i0 + 1].f_i);
  EXPECT_EQ(a.imu_exact[i0].f_i, b.imu_exact[i0].f_i);
  // The servo follows the step: after 10 servo time constants (53 ms) at rest the struts
  // sit c longer than without (the platform stiffness spreads it, so check the lengths).
  const size_t late = b.t.size() - 1;
  EXPECT_LT((b.lengths[late] - a.lengths[late] - c).cwiseAbs().maxCoeff(), 0.05e-6);
}

TEST(ServoHook, NonFiniteCorrectionStopsTheRun) {
  const HexapodScenario s = goldenScenario();
  StrutLengths c = StrutLengths::Zero();
  c[2] = std::numeric_limits<double>::quiet_NaN();
  StepController bad(10, c);
  const HexapodRunResult r = runHexapod(s, 7, 0, &bad);
  EXPECT_EQ(r.summary.status, SimStatus::NonFinite);
  EXPECT_NE(r.summary.message.find("controller"), std::string::npos) << r.summary.message;
}
