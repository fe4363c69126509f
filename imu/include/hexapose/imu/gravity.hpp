#pragma once
/// Gravity at the machine's site: WGS84 normal gravity (GeographicLib NormalGravity) at a
/// geodetic latitude and ellipsoidal height, expressed in the base frame b.
#include <optional>

#include "hexapose/imu/imu_types.hpp"

namespace hexapose::imu {

/// Magnitude of WGS84 normal gravity [m/s^2] at geodetic latitude [rad] and height above
/// the ellipsoid [m] (gravitation plus centrifugal, the vector GeographicLib returns in
/// the out-parameters of NormalGravity::Gravity; the horizontal component, below 1e-5 of
/// g near the surface, is folded into the magnitude).
double normalGravity(double latitude_rad, double height_m);

/// Gravity in b: g_b = R_level_b^T (0, 0, -g), with g = `given_g` [m/s^2] when set, else
/// normalGravity(latitude_rad, height_m). R_level_b is the attitude of b relative to local
/// level (identity for a level base; conventions.md `base.rpy_deg`).
Vec3 gravityInBase(double latitude_rad, double height_m, const Mat3& R_level_b = Mat3::Identity(),
                   std::optional<double> given_g = std::nullopt);

}  // namespace hexapose::imu
