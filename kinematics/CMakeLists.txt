hexapose_module(NAME kinematics PUBLIC_LIBS Eigen3::Eigen)
hexapose_install_module(kinematics PACKAGES "Eigen3 3.4 NO_MODULE")
add_subdirectory(peers)
