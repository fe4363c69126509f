#pragma once
// Short excitation records for the commissioning tests: a commanded multi-axis move with
// rests and reversals (or without reversals), the record the identification reads.
#include <cmath>
#include <vector>

#include "hexapose/commission/identify.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/kinematics/inverse.hpp"
#include "hexapose/sim/hexapod.hpp"

namespace hexapose::testing {

/// A scenario of `cycles` out-and-back moves along varied axes (every strut reverses), or
/// with `reversals` false one move out in each axis that never comes back.
inline sim::HexapodScenario excitationScenario(int cycles, bool reversals = true) {
  sim::HexapodScenario s;
  s.name = "commission-test";
  s.rest_before = 0.3;
  const Pose home = s.geometry.T_b_p_home * Pose{Mat3::Identity(), s.geometry.p_p_tcp};
  const Vec3 dirs[6] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 0), Vec3(0, 1, -1), Vec3(1, 0, 1)};
  const Vec3 rots[6] = {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(0, 1, 1), Vec3(1, 0, 1)};
  Vec3 rpy0 = rpyFromRotation(home.R);
  Vec3 pos = home.p;
  Vec3 rpy = rpy0;
  for (int c = 0; c < cycles; ++c) {
    const int k = c % 6;
    const double amp = 0.02 + 0.01 * (c % 3);
    sim::TcpMove out;
    out.profile = {sim::ProfileShape::JerkLimited, 1.0, 0.2, 2.0 + 1.0 * (c % 3), 60.0};
    out.dwell = 0.15;
    if (reversals) {
      out.position = home.p + amp * dirs[k].normalized();
      out.rpy = rpy0 + 0.02 * rots[k].normalized();
      s.moves.push_back(out);
      sim::TcpMove back = out;
      back.position = home.p - 0.5 * amp * dirs[(k + 2) % 6].normalized();
      back.rpy = rpy0 - 0.015 * rots[(k + 3) % 6].normalized();
      s.moves.push_back(back);
    } else {
      pos += 0.01 * Vec3(1.0, 0.5, -0.3);
      rpy += 0.004 * Vec3(0.2, -0.3, 1.0);
      out.position = pos;
      out.rpy = rpy;
      s.moves.push_back(out);
    }
  }
  if (reversals) {
    sim::TcpMove home_move;
    home_move.position = home.p;
    home_move.rpy = rpy0;
    home_move.dwell = 0.3;
    s.moves.push_back(home_move);
  }
  return s;
}

/// t and commanded lengths of a scenario at its sample rate (no plant).
inline commission::CommissioningRecord commandedRecord(const sim::HexapodScenario& s) {
  commission::CommissioningRecord r;
  r.geometry = s.geometry;
  r.g_b = imu::gravityInBase(s.geometry.site.latitude_rad, s.geometry.site.height_m, s.geometry.R_level_b,
                             s.geometry.site.gravity);
  const sim::CommandedTrajectory traj(s);
  const double dt = 1.0 / s.sample_rate_hz;
  const size_t n = static_cast<size_t>(std::floor(traj.duration() * s.sample_rate_hz + 1e-9)) + 1;
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    r.t.push_back(t);
    r.commanded.push_back(inverseKinematics(s.geometry, traj.platformPose(t)));
  }
  return r;
}

/// A smooth deviation (tens of um and urad at 3 Hz and 40 Hz) on the record's knots.
inline commission::DeviationSpline smoothDeviation(const commission::CommissioningRecord& r, double h) {
  commission::DeviationSpline d = commission::DeviationSpline::covering(r.t.front(), r.t.back(), h);
  for (size_t j = 0; j < d.control.size(); ++j) {
    const double t = d.t0 + (static_cast<double>(j) - 1.0) * h;
    for (int k = 0; k < 6; ++k) {
      const double scale = k < 3 ? 1e-5 : 2e-5;
      d.control[j][k] = scale * (std::sin(2.0 * M_PI * 3.0 * t + k) + 0.3 * std::sin(2.0 * M_PI * 40.0 * t + 2 * k));
    }
  }
  return d;
}

/// The truth of the exact-data tests: every parameter away from the nominal by a few sigma.
inline fusion::MachineModel perturbedTruth(const fusion::MachineModel& nominal) {
  fusion::MachineModel m = nominal;
  const double mk = nominal.flex.mass_over_stiffness[0];
  for (int k = 0; k < 6; ++k) {
    m.flex.mass_over_stiffness[k] = mk * (1.0 + 0.2 * std::sin(1.0 + k));
    m.backlash[k] = 1e-6 * (3.0 + k);
    m.flex.damping_time[k] = nominal.flex.damping_time[k] * (1.0 + 0.3 * std::cos(k));
  }
  m.flex.inertia_over_mass = nominal.flex.inertia_over_mass.cwiseProduct(Vec3(1.1, 0.9, 1.05));
  m.flex.p_p_cg = Vec3(0.01, -0.008, 0.015);
  m.imu.accel_bias = Vec3(2e-3, -1.5e-3, 3e-3);
  m.imu.gyro_bias = Vec3(1e-4, -2e-4, 5e-5);
  m.imu.accel_scale_misalignment << 3e-4, 1e-4, -2e-4, 0.5e-4, -4e-4, 1.5e-4, -1e-4, 2e-4, 2e-4;
  m.imu.gyro_scale_misalignment << -2e-4, 2e-4, 1e-4, -1e-4, 3e-4, -0.5e-4, 1.5e-4, -2e-4, 1e-4;
  m.imu.mount_rotation = Vec3(2e-3, -1e-3, 3e-3);
  m.imu.lever_arm = nominal.imu.lever_arm + Vec3(3e-3, -2e-3, 4e-3);
  m.imu.time_offset = 2.5e-4;
  m.imu = commission::toIdentifiedGauge(m.imu);
  return m;
}

/// The prior of the tests: the drawing's numbers with sensor-file sigmas for the IMU.
inline fusion::MachineModel testPrior(const sim::HexapodScenario& s) {
  const sim::StrutProperties props = sim::strutProperties(s);
  fusion::MachineModel m = fusion::nominalMachineModel(s.platform_mass, s.platform_inertia, props.stiffness,
                                                       props.damping, 5e-6, s.geometry.T_p_i.p);
  m.sigma.accel_bias.setConstant(5e-3);
  m.sigma.gyro_bias.setConstant(5e-4);
  m.sigma.accel_scale_misalignment.setConstant(1e-3);
  m.sigma.gyro_scale_misalignment.setConstant(1e-3);
  return m;
}

}  // namespace hexapose::testing
