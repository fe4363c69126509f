# hexapose::imu: Eigen publicly, GeographicLib (WGS84 gravity) privately. No Ceres: the
# bias-drift fit that needs it is hexapose::imu_fit (imu/fit), so that fusion does not.
include(hexapose-find-geographiclib)
if(NOT GeographicLib_FOUND)
  message(FATAL_ERROR "hexapose::imu needs GeographicLib (Debian: libgeographiclib-dev)")
endif()
# hexapose::lie: the header-only Lie-group core (SO(3) Exp/Log, Vec3/Mat3), not kinematics.
hexapose_module(NAME imu PUBLIC_LIBS hexapose::lie PRIVATE_LIBS GeographicLib::GeographicLib)
hexapose_install_module(imu DEPENDS lie PACKAGES "Eigen3 3.4 NO_MODULE" PRIVATE_PACKAGES "GeographicLib")

# The paper's eq. (2) bias-drift fit by Levenberg-Marquardt (Ceres), declared in
# hexapose/imu/bias_model.hpp beside the model it fits.
add_subdirectory(fit)

# The machine and sensor simulator earns its own target (CVODE), built on imu and kinematics.
add_subdirectory(sim)
