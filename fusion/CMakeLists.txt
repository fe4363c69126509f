hexapose_module(NAME fusion PUBLIC_LIBS hexapose::kinematics hexapose::imu)
hexapose_install_module(fusion DEPENDS kinematics imu)
