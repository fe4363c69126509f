// The per-strut measurement model of the StrutEkf against finite differences.
#include "hexapose/fusion/strut_ekf.hpp"

#include <gtest/gtest.h>

#include "hexapose/kinematics/inverse.hpp"

namespace hexapose {
namespace {

TEST(StrutEkf, EncoderJacobianMatchesFiniteDifferences) {
  const Geometry g = defaultMachineToolGeometry();
  fusion::StrutFilterState x;
  const Pose T_b_p = retract(g.T_b_p_home, (Vec6() << 0.01, -0.02, 0.03, 0.02, -0.01, 0.03).finished());
  const Pose T_b_i = T_b_p * g.T_p_i;
  x.nav.R_b_i = T_b_i.R;
  x.nav.p_b_i = T_b_i.p;
  x.bias.b_a = Vec3(0.01, -0.02, 0.03);
  x.backlash << 1e-6, -2e-6, 0.5e-6, 0, 2e-6, -1e-6;
  x.compliance << 0.1, -0.1, 0.2, 0.0, -0.2, 0.05;
  // a load that depends on b_a linearly: flex = F0 + D (b_a0 - b_a), as the corrector builds it
  fusion::StrutLoadInput load;
  load.d_flex_d_accel_bias << 1, 2, 3, -1, 0, 2, 0.5, 0.5, 0.5, 2, -2, 1, 0, 1, 0, 3, 1, -1;
  load.d_flex_d_accel_bias *= 4e-6;
  load.flex << 30e-6, 32e-6, 28e-6, 31e-6, 29e-6, 30e-6;
  load.sag << 29e-6, 31e-6, 28e-6, 30e-6, 29e-6, 31e-6;
  const Vec3 b_a0 = x.bias.b_a;
  auto zOf = [&](const fusion::StrutFilterState& y) {
    fusion::StrutLoadInput l = load;
    l.flex += load.d_flex_d_accel_bias * (b_a0 - y.bias.b_a);  // (the sag is the command's)
    StrutLengths z;
    fusion::predictEncoders(g, y, l, &z, nullptr);
    return z;
  };
  StrutLengths z0;
  fusion::StrutJacobian H;
  fusion::predictEncoders(g, x, load, &z0, &H);
  EXPECT_LT((z0 - zOf(x)).norm(), 1e-15);
  const double h = 1e-7;
  fusion::StrutJacobian numeric;
  for (int i = 0; i < fusion::strut_ekf::kStates; ++i) {
    fusion::VecS dx = fusion::VecS::Zero();
    dx[i] = h;
    const StrutLengths zp = zOf(fusion::retract(x, dx));
    dx[i] = -h;
    const StrutLengths zm = zOf(fusion::retract(x, dx));
    numeric.col(i) = (zp - zm) / (2 * h);
  }
  for (int i = 0; i < fusion::strut_ekf::kStates; ++i) {
    EXPECT_LT((numeric.col(i) - H.col(i)).norm(), 1e-7 * std::max(1.0, H.col(i).norm())) << "state " << i;
  }
  // and a wrong Jacobian would be seen: the pose columns are not zero
  EXPECT_GT(H.middleCols<3>(fusion::strut_ekf::kPos).norm(), 0.5);
}

}  // namespace
}  // namespace hexapose
