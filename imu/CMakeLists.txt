hexapose_module(NAME imu PUBLIC_LIBS Eigen3::Eigen PRIVATE_LIBS ${GeographicLib_LIBRARIES} Ceres::ceres)
target_include_directories(hexapose_imu SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_compile_definitions(hexapose_imu PUBLIC EIGEN_RUNTIME_NO_MALLOC)

# The machine and sensor simulator earns its own target (CVODE), built on imu and kinematics.
add_subdirectory(sim)
