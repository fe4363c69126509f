// The per-strut estimator (issue 8) on the simulated machine and under faults. The machine
// model is the nominal one (HexapodScenario::nominal(), the drawing), never the as-built truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "alloc_counter.hpp"
#include "analytic_trajectory.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/sim/hexapod.hpp"
#include "nominal_options.hpp"
#include "sanitized.hpp"

namespace hexapose {
namespace {

const std::string kConfig = HEXAPOSE_SOURCE_DIR "/config";

struct Outcome {
  std::vector<fusion::ErrorRow> rows;
  fusion::PipelineResult result;
  std::vector<Pose> T_b_p_commanded;  ///< of samples 0..n-1 (result.samples[k] is sample k + 1)
  const fusion::ErrorRow& row(const std::string& id) const {
    for (const auto& r : rows) {
      if (r.id == id) return r;
    }
    throw std::runtime_error("no row " + id);
  }
};

Outcome estimate(const sim::HexapodScenario& scenario, uint64_t seed) {
  const sim::HexapodRunResult run = sim::runHexapod(scenario, seed, 0);
  EXPECT_TRUE(run.summary.ok()) << run.summary.message;
  Outcome o;
  o.result = fusion::runPipeline(scenario.geometry, test::nominalOptions(scenario),
                                 {run.imu, run.encoders, run.T_b_p_commanded});
  EXPECT_TRUE(o.result.ok()) << o.result.message;
  o.rows = fusion::errorTable(scenario.geometry, o.result, run.T_b_p, run.T_b_p_commanded, scenario.sample_rate_hz);
  o.T_b_p_commanded = run.T_b_p_commanded;
  return o;
}

TEST(Estimator, NeverWorseThanTheEncodersOnEveryShippedHexapodScenario) {
  int scenarios = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kConfig + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const io::ScenarioConfig config = io::loadScenario(entry.path().string());
    if (!config.hexapod) continue;
    // the three long records (60 s each) run in NeverWorseOnTheLongRecordsSlow below (the dwell
    // also in AStaticDwellIsHeld..., shortened under the sanitizers)
    const std::string file = entry.path().filename().string();
    if (file == "hexapod-contour.yaml" || file == "commissioning.yaml" || file == "hexapod-dwell.yaml") continue;
    ++scenarios;
    for (const uint64_t seed : {config.seed, uint64_t{7}, uint64_t{11}}) {
      const Outcome o = estimate(*config.hexapod, seed);
      const fusion::ErrorRow& enc = o.row("encoder_fk");
      const fusion::ErrorRow& fused = o.row("fused");
      const std::string what = entry.path().filename().string() + " seed " + std::to_string(seed);
      EXPECT_LE(fused.position_rms, enc.position_rms) << what;
      EXPECT_LE(fused.position_max, enc.position_max) << what;
      EXPECT_LE(fused.rotation_rms, enc.rotation_rms) << what;
      EXPECT_LE(fused.rotation_max, enc.rotation_max) << what;
      EXPECT_EQ(o.result.status_counts[static_cast<int>(fusion::CorrectorStatus::NonFinite)], 0) << what;
    }
  }
  EXPECT_GE(scenarios, 1);
}

// The three 60 s records (Release about 15 s; "Slow": the sanitizer pass skips it). Before the
// play-operator backlash model this failed: contour maxima 23.2 um / 34.7 urad against the
// encoders' 21.3 / 31.1; measured after it (seed of the file): contour 5.85 / 11.69 um,
// 15.6 / 25.0 urad; commissioning 5.51 / 26.9 um, 14.1 / 58.4 urad (encoders 14.8 / 97.3 um,
// 21.0 / 89.7 urad).
TEST(Estimator, NeverWorseOnTheLongRecordsSlow) {
  for (const char* name : {"hexapod-contour.yaml", "commissioning.yaml", "hexapod-dwell.yaml"}) {
    const io::ScenarioConfig config = io::loadScenario(kConfig + "/scenarios/" + name);
    ASSERT_TRUE(config.hexapod);
    for (const uint64_t seed : {config.seed, uint64_t{7}, uint64_t{11}}) {
      const Outcome o = estimate(*config.hexapod, seed);
      // the contour never stops once it has started (its command moves by more than the
      // stationarity's tolerance per cycle): never stationary from there on
      if (std::string(name) == "hexapod-contour.yaml") {
        const double tolerance = fusion::CorrectorOptions{}.stationary_command_tolerance;
        bool started = false;
        int stationary = 0;
        for (size_t k = 0; k < o.result.samples.size(); ++k) {
          started = started || poseError(o.T_b_p_commanded[k], o.T_b_p_commanded[k + 1]).norm() > tolerance;
          stationary += started && o.result.samples[k].output.stationary ? 1 : 0;
        }
        EXPECT_TRUE(started);
        EXPECT_EQ(stationary, 0) << seed;
      }
      EXPECT_LE(o.row("fused").position_rms, o.row("encoder_fk").position_rms) << name << " " << seed;
      EXPECT_LE(o.row("fused").position_max, o.row("encoder_fk").position_max) << name << " " << seed;
      EXPECT_LE(o.row("fused").rotation_rms, o.row("encoder_fk").rotation_rms) << name << " " << seed;
      EXPECT_LE(o.row("fused").rotation_max, o.row("encoder_fk").rotation_max) << name << " " << seed;
    }
  }
}

// The navigation-grade IMU holds the attitude better than the encoders measure it
// (fusion::adaptToHoldingGyro). With only consider compliance and the encoder-FK fallback,
// hexapod-100mm seeds 10, 11, 19 were worse than the encoders in rotation RMS (16.1, 18.2,
// 14.65 against 14.59 urad): the backlash offsets, free to follow the updates, absorbed the
// attitude error the accelerometer's uncalibrated mount and time offset made during the
// move. With the offsets as consider parameters and those priors in the strapdown the filter
// is published throughout; measured seeds 1-20: 4.1 um mean position RMS (encoders 13.2),
// 11.3 urad rotation RMS (14.6), never worse (README). The 60 s records: README.
TEST(Estimator, NeverWorseThanTheEncodersWithTheNavigationGradeImu) {
  sim::HexapodScenario scenario = *io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml").hexapod;
  EXPECT_FALSE(test::nominalOptions(scenario).compliance_consider);  // the MEMS gyro: defaults
  EXPECT_FALSE(test::nominalOptions(scenario).backlash_consider);
  scenario.imu = io::loadSensor(kConfig + "/sensors/navigation-grade.yaml").imu;
  EXPECT_TRUE(test::nominalOptions(scenario).compliance_consider);
  EXPECT_TRUE(test::nominalOptions(scenario).backlash_consider);
  for (const uint64_t seed : {uint64_t{2003}, uint64_t{10}, uint64_t{11}, uint64_t{19}}) {
    const Outcome o = estimate(scenario, seed);
    const fusion::ErrorRow& enc = o.row("encoder_fk");
    const fusion::ErrorRow& fused = o.row("fused");
    const std::string what = "seed " + std::to_string(seed);
    EXPECT_LE(fused.position_rms, enc.position_rms) << what;
    EXPECT_LE(fused.position_max, enc.position_max) << what;
    EXPECT_LE(fused.rotation_rms, enc.rotation_rms) << what;
    EXPECT_LE(fused.rotation_max, enc.rotation_max) << what;
    // and not by falling back (before: 12.0-12.4 um): the filter itself is published
    EXPECT_LE(fused.position_rms, 0.5 * enc.position_rms) << what;
  }
}

// A minute at rest (hexapod-dwell): the encoder reading is constant, and before the stationary
// updates the filter jittered around it (nominal MEMS: 3.23 / 3.99 um against the encoders'
// constant 3.22, 12.80 / 16.27 urad against 12.74). Held at rest it converges: measured
// 3.2199 / 3.2199 um, 12.7379 / 12.7379 urad with either IMU (encoders 3.2202, 12.7379).
// Under the sanitizers (81 s for the minute) the same checks on 10 s of it.
TEST(Estimator, AStaticDwellIsHeldAndNeverWorseThanTheEncodersWithEitherImu) {
  const io::ScenarioConfig config = io::loadScenario(kConfig + "/scenarios/hexapod-dwell.yaml");
  ASSERT_TRUE(config.hexapod);
  sim::HexapodScenario dwell = *config.hexapod;
  ASSERT_EQ(dwell.moves.size(), 1u);
  if (test::kSanitized) dwell.moves.back().dwell = 10.0;
  for (const char* sensor : {"mems-industrial", "navigation-grade"}) {
    sim::HexapodScenario scenario = dwell;
    scenario.imu = io::loadSensor(kConfig + "/sensors/" + sensor + ".yaml").imu;
    const Outcome o = estimate(scenario, config.seed);
    const fusion::ErrorRow& enc = o.row("encoder_fk");
    const fusion::ErrorRow& fused = o.row("fused");
    EXPECT_LE(fused.position_rms, enc.position_rms) << sensor;
    EXPECT_LE(fused.position_max, enc.position_max) << sensor;
    EXPECT_LE(fused.rotation_rms, enc.rotation_rms) << sensor;
    EXPECT_LE(fused.rotation_max, enc.rotation_max) << sensor;
    // stationary in every cycle (a reset is at rest), and no jitter left: max within 1 nm of RMS
    EXPECT_EQ(o.result.samples.back().output.stationary_cycles, static_cast<int64_t>(o.result.samples.size()));
    EXPECT_LT(fused.position_max - fused.position_rms, 1e-9) << sensor;
  }
  // without the stationary updates the MEMS filter follows its own noise (the issue)
  const sim::HexapodRunResult run = sim::runHexapod(dwell, config.seed, 0);
  fusion::CorrectorOptions off = test::nominalOptions(dwell);
  off.stationary_updates = false;
  Outcome o;
  o.result = fusion::runPipeline(dwell.geometry, off, {run.imu, run.encoders, run.T_b_p_commanded});
  o.rows = fusion::errorTable(dwell.geometry, o.result, run.T_b_p, run.T_b_p_commanded, dwell.sample_rate_hz);
  EXPECT_GT(o.row("fused").position_max, o.row("encoder_fk").position_max + 0.3e-6);
  EXPECT_EQ(o.result.samples.back().output.stationary_cycles, 0);
}

// The stationary updates start only once the command has been held for the settle time, after
// the structure's ringing: at every stationary cycle of hexapod-100mm the true TCP is within
// 0.1 um of where it comes to rest (the 40 Hz ringing: 0.9 um 0.1 s after the move, 0.04 um at
// 0.5 s), and the move itself and its first 0.5 s after are never stationary.
TEST(Estimator, StationaryOnlyAtRestAfterTheRinging) {
  const sim::HexapodScenario scenario = *io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml").hexapod;
  const sim::HexapodRunResult run = sim::runHexapod(scenario, 2003, 0);
  ASSERT_TRUE(run.summary.ok());
  const fusion::CorrectorOptions options = test::nominalOptions(scenario);
  const fusion::PipelineResult r =
      fusion::runPipeline(scenario.geometry, options, {run.imu, run.encoders, run.T_b_p_commanded});
  ASSERT_TRUE(r.ok());
  size_t first_move = 0, last_move = 0;  // the samples whose command moved by more than the tolerance
  for (size_t k = 1; k < run.T_b_p_commanded.size(); ++k) {
    const Vec6 d = poseError(run.T_b_p_commanded[k - 1], run.T_b_p_commanded[k]);
    if (d.norm() <= options.stationary_command_tolerance) continue;
    if (first_move == 0) first_move = k;
    last_move = k;
  }
  ASSERT_GE(first_move, 500u);
  ASSERT_GT(last_move, first_move);
  const Vec3 p_rest = run.T_b_p.back().act(scenario.geometry.p_p_tcp);
  int before = 0, moving = 0, after = 0;
  for (size_t k = 0; k < r.samples.size(); ++k) {
    const size_t i = k + 1;  // samples[k] is sample k + 1 of the record
    if (!r.samples[k].output.stationary) continue;
    if (i < first_move) {
      ++before;                        // the rest before the move
    } else if (i < last_move + 500) {  // the settle time: 500 held cycles
      ++moving;
      ADD_FAILURE() << "stationary at sample " << i << ", last move " << last_move;
    } else {
      ++after;
      EXPECT_LT((run.T_b_p[i].act(scenario.geometry.p_p_tcp) - p_rest).norm(), 0.1e-6) << i;
    }
  }
  EXPECT_GT(before, 400);
  EXPECT_EQ(moving, 0);
  EXPECT_GT(after, 900);
}

TEST(Estimator, Hexapod100mmWithTheNominalModel) {
  // Measured (seed 2003, as-built truth): fused 3.58 um RMS / 10.1 um max against the
  // encoders' 13.2 / 60.4 (2.35 / 7.5 with the older mirrored-offset backlash model, which
  // failed on the contour and with a navigation-grade IMU).
  const sim::HexapodScenario scenario = *io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml").hexapod;
  const Outcome o = estimate(scenario, 2003);
  const fusion::ErrorRow& enc = o.row("encoder_fk");
  const fusion::ErrorRow& fused = o.row("fused");
  EXPECT_GT(enc.position_max, 30e-6);  // the flex is really there
  EXPECT_LE(fused.position_rms, 4e-6);
  EXPECT_LE(fused.position_max, 12e-6);
  EXPECT_LT(fused.position_hp20_rms, 0.5 * enc.position_hp20_rms);
  EXPECT_GT(o.row("imu_strapdown").position_rms, 100.0 * fused.position_rms);  // the IMU alone drifts
}

/// Exact data of the analytic trajectory with every model term and state on: the encoders
/// read IK + flex - sag of the machine model, the IMU the exact specific force.
TEST(Estimator, ExactDataGiveTheExactPoseWithAllStatesOn) {
  Geometry g = defaultMachineToolGeometry();
  g.T_p_i.p.setZero();  // IMU at the CoM: the lever-arm term needs the (band-limited) gyro derivative
  const Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  test::AnalyticTrajectory traj;
  traj.T0 = g.T_b_p_home;
  const imu::ImuMount mount{g.T_p_i.R, g.T_p_i.p};
  fusion::CorrectorOptions options;
  // no torque term (the gyro derivative is band-limited, not exact) and no damping term
  options.machine = fusion::nominalMachineModel(60.0, Vec3::Zero(), 1.5e7, 0.0, 5e-6, g.T_p_i.p);
  options.machine.sag = {60.0, 1.5e7};
  options.compliance_states = true;
  options.time_offset_state = true;
  options.strut_length_sigma = 0.3e-6;
  options.ekf.accel_noise_density = 1e-4;
  options.ekf.gyro_noise_density = 1e-5;
  // the start is the trajectory's turning point (velocity zero, 2 m/s^2), not a rest: a reset
  // with the stationary updates takes the load at reset for gravity alone
  options.stationary_updates = false;
  fusion::PoseCorrector corrector(g, options);
  // the drives' play as the model has it (5 um: the reading follows the motor l + flex only
  // with the play taken up on one side), centred at the start
  const double half_play = 2.5e-6;
  bool started = false;
  StrutLengths reading = StrutLengths::Zero();
  Pose T_commanded = g.T_b_p_home;  // the command the servos follow: motor l + flex = l_c + sag
  auto encoders = [&](double t) {
    const Pose T = traj.pose(t);
    Mat66 J;
    const StrutLengths l = inverseKinematics(g, T, nullptr, &J);
    const imu::RigidMotion m = traj.motion(t);
    const Vec3 f_p = T.R.transpose() * (m.a_b_p - g_b);
    StrutLengths flex, sag;
    fusion::strutFlex(options.machine.flex, J,
                      fusion::platformLoadFromImu(f_p, m.w_p, m.dw_p, Vec3::Zero(), Vec3::Zero()), &flex);
    fusion::sagFeedForward(options.machine.sag, T, J, g_b, &sag);
    const StrutLengths motor = l + flex;
    forwardKinematics(g, StrutLengths(motor - sag), T, &T_commanded);
    if (!started) reading = motor;
    started = true;
    reading =
        reading.cwiseMax(motor - StrutLengths::Constant(half_play)).cwiseMin(motor + StrutLengths::Constant(half_play));
    return StrutLengths(reading - sag);
  };
  const double t0 = 0.25 / traj.frequency;
  T_commanded = traj.pose(t0);
  const StrutLengths z0 = encoders(t0);
  ASSERT_EQ(corrector.reset(imu::exactImuSample(t0, traj.motion(t0), mount, g_b), z0, T_commanded),
            fusion::CorrectorStatus::Ok);
  double worst = 0.0, worst_rot = 0.0;
  int not_ok = 0;
  for (int k = 1; k <= 2000; ++k) {
    const double t = t0 + k * 1e-3;
    fusion::CorrectorOutput out;
    const StrutLengths z = encoders(t);
    if (corrector.step(imu::exactImuSample(t, traj.motion(t), mount, g_b), z, T_commanded, &out) !=
        fusion::CorrectorStatus::Ok) {
      ++not_ok;
    }
    worst = std::max(worst, (out.p_b_tcp - traj.pose(t).act(g.p_p_tcp)).norm());
    worst_rot = std::max(worst_rot, logSO3(traj.pose(t).R.transpose() * out.T_b_p_fused.R).norm());
  }
  EXPECT_EQ(not_ok, 0);
  // measured 1.5e-7 m / 3.3e-7 rad: the compliance states (weakly observable) take up part of
  // the start transient (c moves by ~1 %, times ~10 um of dynamic flex)
  EXPECT_LT(worst, 5e-7);
  EXPECT_LT(worst_rot, 5e-7);
  // every drive's play is taken up (the trajectory moves all struts): offsets at +-h exactly
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(std::abs(corrector.ekf().x().backlash[k]), half_play, 1e-8) << k;
  EXPECT_LT(std::abs(corrector.ekf().x().time_offset), 1e-6);
  EXPECT_LT(corrector.ekf().x().compliance.cwiseAbs().maxCoeff(), 1e-2);
}

/// A corrector at rest on the home pose with the nominal model of hexapod-100mm.
struct AtRest {
  Geometry g = defaultMachineToolGeometry();
  Vec3 g_b = imu::gravityInBase(g.site.latitude_rad, g.site.height_m);
  fusion::CorrectorOptions options;
  std::unique_ptr<fusion::PoseCorrector> corrector;
  StrutLengths l;
  double t = 0.0;
  explicit AtRest(const fusion::CorrectorOptions& o) : options(o) {
    corrector = std::make_unique<fusion::PoseCorrector>(g, options);
    // the encoders at rest read l + flex - sag = l (the feed-forward is the nominal flex)
    l = inverseKinematics(g, g.T_b_p_home);
    EXPECT_EQ(corrector->reset(sample(0.0), l, g.T_b_p_home), fusion::CorrectorStatus::Ok);
  }
  imu::ImuSample sample(double time) const {
    const imu::RigidMotion rest{g.T_b_p_home.R, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    return imu::exactImuSample(time, rest, {g.T_p_i.R, g.T_p_i.p}, g_b);
  }
  fusion::CorrectorStatus step(const imu::ImuSample& s, const StrutLengths& lengths, fusion::CorrectorOutput* out,
                               const Pose* commanded = nullptr) {
    return corrector->step(s, lengths, commanded != nullptr ? *commanded : g.T_b_p_home, out);
  }
  fusion::CorrectorStatus next(fusion::CorrectorOutput* out) {
    t += 1e-3;
    return step(sample(t), l, out);
  }
};

fusion::CorrectorOptions restOptions() {
  const sim::HexapodScenario scenario = *io::loadScenario(kConfig + "/scenarios/hexapod-100mm.yaml").hexapod;
  fusion::CorrectorOptions o = test::nominalOptions(scenario);
  o.imu_delay = 0.0;
  return o;
}

bool finite(const fusion::CorrectorOutput& out) {
  return out.T_b_p_fused.allFinite() && out.p_b_tcp.allFinite() && out.xi_error.allFinite() &&
         out.strut_corrections.allFinite();
}

TEST(Estimator, EachFaultHasItsStatusAndNoNaNLeavesStep) {
  AtRest r(restOptions());
  fusion::CorrectorOutput out;
  for (int k = 0; k < 20; ++k) ASSERT_EQ(r.next(&out), fusion::CorrectorStatus::Ok);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // NaN strut: skipped, the other five update
  StrutLengths one_nan = r.l;
  one_nan[2] = nan;
  r.t += 1e-3;
  EXPECT_EQ(r.step(r.sample(r.t), one_nan, &out), fusion::CorrectorStatus::StrutSkipped);
  EXPECT_EQ(out.struts_used, 5);
  EXPECT_TRUE(finite(out));
  // NaN IMU: held sample
  imu::ImuSample bad = r.sample(r.t += 1e-3);
  bad.f_i.x() = nan;
  EXPECT_EQ(r.step(bad, r.l, &out), fusion::CorrectorStatus::ImuFault);
  EXPECT_TRUE(finite(out));
  // time backwards: state unchanged, last pose repeated
  EXPECT_EQ(r.step(r.sample(r.t - 5e-3), r.l, &out), fusion::CorrectorStatus::BadTimeStep);
  EXPECT_TRUE(finite(out));
  // one dropped sample, then a long gap (re-seeded from the encoders)
  r.t += 2e-3;
  EXPECT_EQ(r.step(r.sample(r.t), r.l, &out), fusion::CorrectorStatus::TimeGap);
  EXPECT_TRUE(finite(out));
  r.t += 0.2;
  EXPECT_EQ(r.step(r.sample(r.t), r.l, &out), fusion::CorrectorStatus::TimeGap);
  EXPECT_TRUE(finite(out));
  EXPECT_LT((out.p_b_tcp - r.g.T_b_p_home.act(r.g.p_p_tcp)).norm(), 1e-6);
  // non-finite command: estimation goes on, corrections are zero
  Pose bad_command = r.g.T_b_p_home;
  bad_command.p.x() = nan;
  r.t += 1e-3;
  EXPECT_EQ(r.step(r.sample(r.t), r.l, &out, &bad_command), fusion::CorrectorStatus::CommandNonFinite);
  EXPECT_TRUE(finite(out));
  EXPECT_EQ(out.strut_corrections.norm(), 0.0);
  for (int k = 0; k < 5; ++k) r.next(&out);
  EXPECT_EQ(r.next(&out), fusion::CorrectorStatus::Ok);
}

TEST(Estimator, SaturatedImuIsFlagged) {
  fusion::CorrectorOptions o = restOptions();
  o.accel_range = 9.0;  // gravity alone saturates the vertical axis
  AtRest r(o);
  fusion::CorrectorOutput out;
  EXPECT_EQ(r.next(&out), fusion::CorrectorStatus::ImuSaturated);
  EXPECT_TRUE(finite(out));
}

TEST(Estimator, SingularJacobianLowersTheWeight) {
  // A platform folded flat onto the base plane is singular (all struts in one plane): the
  // flex cannot be predicted, the status says so and nothing becomes Inf.
  fusion::CorrectorOptions o = restOptions();
  AtRest r(o);
  fusion::CorrectorOutput out;
  Mat66 J;
  const Geometry& g = r.g;
  Pose flat = g.T_b_p_home;
  flat.p.z() = 0.0;
  inverseKinematics(g, flat, nullptr, &J);
  StrutLengths flex;
  EXPECT_FALSE(fusion::strutFlex(r.corrector->machine().flex, J, fusion::PlatformLoad{}, &flex));
  EXPECT_TRUE(flex.allFinite());
}

TEST(Estimator, InconsistentEncodersFallBackToTheEncoderFkAndRecover) {
  fusion::CorrectorOptions o = restOptions();
  AtRest r(o);
  fusion::CorrectorOutput out;
  for (int k = 0; k < 50; ++k) r.next(&out);
  // a strut that reads 20 um more than the model (backlash included) allows, for a while
  StrutLengths off = r.l;
  off[1] += 20e-6;
  int fallback = 0;
  for (int k = 0; k < 400; ++k) {
    r.t += 1e-3;
    r.step(r.sample(r.t), off, &out);
    // raised, if not returned: held at rest the filter is certain enough to gate the strut
    // out as well (StrutSkipped, the more severe status)
    if ((out.status_flags & (1u << static_cast<unsigned>(fusion::CorrectorStatus::EncoderFallback))) != 0) {
      ++fallback;
      EXPECT_FALSE(out.fused_published);
      // the published pose stays within the bound of the encoder FK
      EXPECT_LE(poseError(out.T_b_p_fk, out.T_b_p_fused).head<3>().norm(), o.fallback_max_position + 1e-12);
    }
    EXPECT_TRUE(finite(out));
  }
  EXPECT_GT(fallback, 0);
  fusion::CorrectorStatus last = fusion::CorrectorStatus::EncoderFallback;
  for (int k = 0; k < 2000; ++k) last = r.next(&out);
  EXPECT_EQ(last, fusion::CorrectorStatus::Ok);
  EXPECT_TRUE(out.fused_published);
}

// One tick with every stage on allocates nothing: the compliance states, the IMU lead, and the
// holding-gyro stages (backlash as consider parameters, the IMU model's noise, the FK
// covariance comparison of the integrity monitor, which falls back at rest with this
// short history: the FK is still more certain than the filter's initial sigmas).
void expectStepAllocatesNothing(const fusion::CorrectorOptions& o, fusion::CorrectorStatus expected) {
  AtRest r(o);
  fusion::CorrectorOutput out;
  for (int k = 0; k < 5; ++k) r.next(&out);
  const imu::ImuSample s = r.sample(r.t + 1e-3);
  const std::size_t before = test::allocationCount();
  Eigen::internal::set_is_malloc_allowed(false);
  const fusion::CorrectorStatus status = r.step(s, r.l, &out);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_EQ(status, expected);
  EXPECT_EQ(out.stationary, o.stationary_updates);  // at rest: the held filter and its pseudo-measurements
}

TEST(Estimator, StepAllocatesNothingWithEveryStageOn) {
  fusion::CorrectorOptions o = restOptions();
  o.compliance_states = true;
  o.imu_delay = 1e-3;
  expectStepAllocatesNothing(o, fusion::CorrectorStatus::Ok);
  o.compliance_states = false;
  o.compliance_consider = true;
  o.backlash_consider = true;
  o.imu_model_correlation_time = 0.1;
  o.publish_when_more_certain = true;
  o.stationary_updates = false;
  expectStepAllocatesNothing(o, fusion::CorrectorStatus::EncoderFallback);
  // held at rest, five cycles of averaged encoders make the filter more certain than the FK
  o.stationary_updates = true;
  expectStepAllocatesNothing(o, fusion::CorrectorStatus::Ok);
}

// A cut the encoders cannot see (hexapod-ringing.yaml: 40 Hz, 25 N on the tool): with the
// tight compliance sigmas of a commissioned file each strut's gate rejects the cut's flex and
// the filter falls back to the encoders; a stated process force (process_force_sigma) puts
// that flex into the readings' noise and the IMU's view of the vibration back (Release 0.1 s).
TEST(Estimator, AStatedProcessForceKeepsACommissionedFilterThroughACut) {
  const io::ScenarioConfig config = io::loadScenario(kConfig + "/scenarios/hexapod-ringing.yaml");
  const sim::HexapodScenario& s = *config.hexapod;
  ASSERT_FALSE(s.tool_force.empty());
  const sim::HexapodRunResult run = sim::runHexapod(s, config.seed, 0);
  ASSERT_TRUE(run.summary.ok()) << run.summary.message;
  fusion::CorrectorOptions tight = test::nominalOptions(s);
  tight.machine.sigma.mass_over_stiffness = 0.012 * tight.machine.flex.mass_over_stiffness;  // a commissioned file's
  fusion::CorrectorOptions cut = tight;
  cut.process_force_sigma = 25.0;
  double ratio[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    const fusion::PipelineResult r =
        fusion::runPipeline(s.geometry, i == 0 ? tight : cut, {run.imu, run.encoders, run.T_b_p_commanded});
    ASSERT_TRUE(r.ok()) << r.message;
    const std::vector<fusion::ErrorRow> rows =
        fusion::errorTable(s.geometry, r, run.T_b_p, run.T_b_p_commanded, s.sample_rate_hz);
    const auto row = [&](const std::string& id) {
      for (const auto& x : rows)
        if (x.id == id) return x;
      throw std::runtime_error("no row " + id);
    };
    ratio[i] = row("fused").position_rms / row("encoder_fk").position_rms;
    EXPECT_LE(row("fused").position_max, row("encoder_fk").position_max);
    EXPECT_LE(row("fused").rotation_max, row("encoder_fk").rotation_max);
  }
  EXPECT_GT(ratio[0], 0.5) << "the tight model gates the cut out";
  EXPECT_LT(ratio[1], 0.2) << "with the stated force the IMU's view of the vibration counts";
}

}  // namespace
}  // namespace hexapose
