// The design card's literal pipeline (fusion/card_pipeline.hpp, issue 8's card_pipeline row)
// on a record with rests: a 50 mm move along x between two rests, the IMU with a bias and a
// bias drift, the encoders with their resolution.
#include <gtest/gtest.h>

#include <random>

#include "hexapose/fusion/card_pipeline.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {
namespace {

struct Synthetic {
  Geometry g = defaultMachineToolGeometry();
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> encoders;
  std::vector<Pose> truth;
  std::size_t move_begin = 0, move_end = 0;  ///< first and last sample of the commanded move
};

/// Rest 0.3 s, a quintic 50 mm move along x of b in 0.6 s, rest 0.6 s, at 1 kHz.
/// drift: accelerometer and gyro bias drift [m/s^2/s], [rad/s/s] on top of a constant bias.
Synthetic makeRecord(bool errors) {
  Synthetic s;
  const Vec3 g_b = imu::gravityInBase(s.g.site.latitude_rad, s.g.site.height_m, s.g.R_level_b, s.g.site.gravity);
  const imu::ImuMount mount{s.g.T_p_i.R, s.g.T_p_i.p};
  const double t_rest = 0.3, T = 0.6, D = 0.05, rate = 1000.0;
  const int n = static_cast<int>((t_rest + T + 0.6) * rate) + 1;
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-0.5e-6, 0.5e-6);
  for (int k = 0; k < n; ++k) {
    const double t = k / rate;
    const double tau = std::clamp((t - t_rest) / T, 0.0, 1.0);
    const double s_pos = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double s_acc =
        (t > t_rest && t < t_rest + T) ? (60 * tau - 180 * tau * tau + 120 * tau * tau * tau) / (T * T) : 0.0;
    Pose pose = s.g.T_b_p_home;
    pose.p.x() += D * s_pos;
    imu::RigidMotion motion;
    motion.R_b_p = pose.R;
    motion.a_b_p = Vec3(D * s_acc, 0.0, 0.0);
    imu::ImuSample sample = imu::exactImuSample(t, motion, mount, g_b);
    if (errors) {
      sample.f_i += Vec3(0.02, -0.01, 0.015) + Vec3(0.004, 0.002, -0.003) * t +
                    1e-3 * Vec3(normal(rng), normal(rng), normal(rng));
      sample.w_i +=
          Vec3(2e-4, -1e-4, 5e-5) + Vec3(2e-5, 1e-5, 0.0) * t + 1e-5 * Vec3(normal(rng), normal(rng), normal(rng));
    }
    s.imu.push_back(sample);
    StrutLengths l = inverseKinematics(s.g, pose);
    if (errors) {
      for (int j = 0; j < 6; ++j) l[j] += uniform(rng);
    }
    s.encoders.push_back(l);
    s.truth.push_back(pose);
    if (tau > 0.0 && s.move_begin == 0) s.move_begin = static_cast<std::size_t>(k);
    if (tau > 0.0 && tau < 1.0) s.move_end = static_cast<std::size_t>(k) + 1;
  }
  return s;
}

double rmsPosition(const std::vector<Pose>& a, const std::vector<Pose>& b, const Vec3& p_p_tcp) {
  double sum = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += (a[k].act(p_p_tcp) - b[k].act(p_p_tcp)).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

TEST(CardPipeline, ExactDataGiveTheExactPoseAndOneWindowBetweenTheRests) {
  const Synthetic s = makeRecord(false);
  const fusion::CardPipelineResult r = fusion::cardPipeline(s.g, s.imu, s.encoders, s.truth);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.windows.size(), 2u);
  EXPECT_EQ(r.windows[0] + 1, s.move_begin);  // the last still sample before the move
  EXPECT_NEAR(static_cast<double>(r.windows[1]), static_cast<double>(s.move_end) + 300.0, 2.0);  // settle_s = 0.3 s
  EXPECT_LT(r.bias.b_a.norm(), 1e-9);
  EXPECT_LT(rmsPosition(r.T_b_p_seed, s.truth, s.g.p_p_tcp), 1e-6);
  EXPECT_LT(rmsPosition(r.T_b_p, s.truth, s.g.p_p_tcp), 1e-9);
  EXPECT_EQ(r.fk_fallbacks, 0);
}

TEST(CardPipeline, ReconstructionRemovesTheDriftAndTheSeedLeadsToTheEncoderFk) {
  const Synthetic s = makeRecord(true);
  const fusion::CardPipelineResult r = fusion::cardPipeline(s.g, s.imu, s.encoders, s.truth);
  ASSERT_TRUE(r.ok()) << r.message;
  // bias from the first rest (0.2 s): the constant part, plus the drift up to then
  EXPECT_NEAR(r.bias.b_g.x(), 2e-4 + 2e-5 * 0.1, 5e-6);
  const double raw = rmsPosition(r.T_b_p_raw, s.truth, s.g.p_p_tcp);
  const double seed = rmsPosition(r.T_b_p_seed, s.truth, s.g.p_p_tcp);
  std::printf("card pipeline: strapdown alone %.1f um RMS, reconstructed %.1f um RMS, after FK %.3f um RMS\n",
              raw * 1e6, seed * 1e6, rmsPosition(r.T_b_p, s.truth, s.g.p_p_tcp) * 1e6);
  EXPECT_LT(seed, 0.3 * raw);  // eqs. (8)-(9) take out the velocity drift of the move
  // the seed is only a seed: the Newton solve lands on the encoders' own solution
  Pose previous = s.g.T_b_p_home;
  double worst = 0.0, home_iterations = 0.0;
  for (std::size_t k = 0; k < s.encoders.size(); ++k) {
    Pose T;
    home_iterations += forwardKinematics(s.g, s.encoders[k], s.g.T_b_p_home, &T).iterations;
    forwardKinematics(s.g, s.encoders[k], previous, &T);
    previous = T;
    worst = std::max(worst, (T.p - r.T_b_p[k].p).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(r.mean_fk_iterations, home_iterations / static_cast<double>(s.encoders.size()));
  EXPECT_EQ(r.fk_fallbacks, 0);
}

TEST(CardPipeline, BadInputsAreStatuses) {
  Synthetic s = makeRecord(false);
  std::vector<imu::ImuSample> imu = s.imu;
  imu[10].f_i.x() = NAN;
  EXPECT_EQ(fusion::cardPipeline(s.g, imu, s.encoders, s.truth).status, fusion::CardPipelineStatus::NonFinite);
  imu = s.imu;
  imu[10].t = imu[9].t;
  EXPECT_EQ(fusion::cardPipeline(s.g, imu, s.encoders, s.truth).status, fusion::CardPipelineStatus::BadTime);
  const std::span<const StrutLengths> short_encoders(s.encoders.data(), 5);
  EXPECT_EQ(fusion::cardPipeline(s.g, s.imu, short_encoders, s.truth).status, fusion::CardPipelineStatus::SizeMismatch);
  fusion::CardPipelineOptions o;
  o.settle_s = -1.0;
  const fusion::CardPipelineResult r = fusion::cardPipeline(s.g, s.imu, s.encoders, s.truth, o);
  EXPECT_EQ(r.status, fusion::CardPipelineStatus::InvalidOptions);
  EXPECT_NE(r.message.find("settle_s"), std::string::npos);
}

}  // namespace
}  // namespace hexapose
