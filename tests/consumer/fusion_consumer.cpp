// Consumer of COMPONENTS fusion: one PoseCorrector cycle at rest on the home pose (IMU reads
// -gravity, encoders read the home lengths) must be Ok with corrections below 1 um.
#include <cstdio>

#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/kinematics/inverse.hpp"

int main() {
  using namespace hexapose;
  const Geometry geometry = defaultMachineToolGeometry();
  const Pose& home = geometry.T_b_p_home;
  const StrutLengths lengths = inverseKinematics(geometry, home);
  fusion::PoseCorrector corrector(geometry);
  const Mat3 R_b_i = home.R * geometry.T_p_i.R;
  imu::ImuSample sample{0.0, -(R_b_i.transpose() * corrector.gravity()), Vec3::Zero()};
  const fusion::CorrectorStatus reset = corrector.reset(sample, lengths, home);
  sample.t = 1e-3;
  fusion::CorrectorOutput out;
  const fusion::CorrectorStatus status = corrector.step(sample, lengths, home, &out);
  const double largest = out.strut_corrections.cwiseAbs().maxCoeff();
  std::printf("fusion consumer: reset %s, step %s, largest strut correction %.2e m\n", fusion::toString(reset),
              fusion::toString(status), largest);
  return reset == fusion::CorrectorStatus::Ok && status == fusion::CorrectorStatus::Ok && largest < 1e-6 ? 0 : 1;
}
