#include "hexapose/imu/gravity.hpp"

#include <GeographicLib/NormalGravity.hpp>
#include <cmath>
#include <numbers>

namespace hexapose::imu {

double normalGravity(double latitude_rad, double height_m) {
  const GeographicLib::NormalGravity& wgs84 = GeographicLib::NormalGravity::WGS84();
  double g_north = 0.0, g_up = 0.0;
  // Gravity() returns the potential; the gravity vector (north, up) is in the out-parameters.
  wgs84.Gravity(latitude_rad * 180.0 / std::numbers::pi, height_m, g_north, g_up);
  return std::hypot(g_north, g_up);
}

Vec3 gravityInBase(double latitude_rad, double height_m, const Mat3& R_level_b, std::optional<double> given_g) {
  const double g = given_g ? *given_g : normalGravity(latitude_rad, height_m);
  return R_level_b.transpose() * Vec3(0.0, 0.0, -g);
}

}  // namespace hexapose::imu
