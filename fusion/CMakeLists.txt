hexapose_module(NAME fusion PUBLIC_LIBS hexapose::kinematics hexapose::imu)
