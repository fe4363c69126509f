hexapose_module(NAME kinematics PUBLIC_LIBS Eigen3::Eigen)
# Eigen checks its own heap use where a test forbids it (set_is_malloc_allowed).
target_compile_definitions(hexapose_kinematics PUBLIC EIGEN_RUNTIME_NO_MALLOC)
add_subdirectory(peers)
