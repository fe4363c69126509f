// Consumer of COMPONENTS kinematics: FK of the home pose's strut lengths from a seed 5 mm,
// 10 mrad away must give back the home pose. Exit 0 on success.
#include <cstdio>

#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/geometry.hpp"
#include "hexapose/kinematics/inverse.hpp"

int main() {
  const hexapose::Geometry geometry = hexapose::defaultMachineToolGeometry();
  const hexapose::Pose& home = geometry.T_b_p_home;
  const hexapose::StrutLengths lengths = hexapose::inverseKinematics(geometry, home);
  hexapose::Pose seed = home;
  seed.p += hexapose::Vec3(0.005, -0.003, 0.002);
  seed.R = seed.R * hexapose::Pose::fromRpy(hexapose::Vec3(0.01, -0.005, 0.008), hexapose::Vec3::Zero()).R;
  hexapose::Pose solved;
  const hexapose::FkSummary fk = hexapose::forwardKinematics(geometry, lengths, seed, &solved);
  const double position_error = (solved.p - home.p).norm();
  const double rotation_error = (solved.R - home.R).norm();
  std::printf("kinematics consumer: FK %s in %d iterations, home pose error %.2e m, %.2e\n",
              fk.converged() ? "converged" : "did not converge", fk.iterations, position_error, rotation_error);
  return fk.converged() && position_error < 1e-9 && rotation_error < 1e-9 ? 0 : 1;
}
