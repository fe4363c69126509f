# hexapose::imu_fit: imu::fitBiasModel (paper eq. 2) by Ceres Levenberg-Marquardt. Its
# declaration and types live in hexapose/imu/bias_model.hpp (installed with imu); link this
# component to call the fit.
find_package(Ceres 2.1 REQUIRED GLOBAL)
hexapose_module(NAME imu_fit PUBLIC_LIBS hexapose::imu PRIVATE_LIBS Ceres::ceres)
hexapose_install_module(imu_fit DEPENDS imu PRIVATE_PACKAGES "Ceres 2.1")
