# hexapose::commission (issue 9): identify the machine model from one recorded excitation
# move, one batch least-squares problem (Ceres) over the whole record.
hexapose_module(NAME commission PUBLIC_LIBS hexapose::fusion hexapose::sim PRIVATE_LIBS Ceres::ceres)
