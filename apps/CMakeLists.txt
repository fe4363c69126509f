find_package(yaml-cpp REQUIRED GLOBAL)
find_package(CLI11 2.1 REQUIRED GLOBAL)
find_package(nlohmann_json 3 REQUIRED GLOBAL)  # JSON outputs of fk-bench, paper, estimate --closed-loop

# io: CSV and YAML at the edges (used by apps and app tests, never by the math).
file(GLOB _io_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/io/src/*.cpp")
add_library(hexapose_io ${_io_sources})
add_library(hexapose::io ALIAS hexapose_io)
target_include_directories(hexapose_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/io/include>)
target_link_libraries(hexapose_io PUBLIC hexapose::kinematics hexapose::imu hexapose::sim hexapose::fusion yaml-cpp)
target_compile_features(hexapose_io PUBLIC cxx_std_20)
set_target_properties(hexapose_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
hexapose_install_module(io DEPENDS kinematics imu sim fusion PACKAGES "yaml-cpp" INCLUDE_DIRS io/include)

# The one `hexapose` command: each apps/commands/*.cpp registers one subcommand. The commands
# are an object library so that the fuzz target fuzz_cli (tests/fuzz) links the same objects
# with its own main instead of compiling every command a second time.
file(GLOB _command_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp")
add_library(hexapose_commands OBJECT ${_command_sources})
target_include_directories(hexapose_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hexapose_commands PUBLIC hexapose::io hexapose::imu_fit CLI11::CLI11 nlohmann_json::nlohmann_json Ceres::ceres
  SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
target_compile_definitions(hexapose_commands PUBLIC HEXAPOSE_VERSION="${PROJECT_VERSION}")  # apps/hexapose.cpp: --version
# CI time: the ~20 command TUs share one precompiled header of the heavy third-party headers
# they include (CLI11, Eigen, yaml-cpp, nlohmann-json: 2.8, 1.8, 1.4 and 2.6 s of GCC 12's
# front end each on their own; estimate.cpp spends 6.8 of its 14.8 s there).
target_precompile_headers(hexapose_commands PRIVATE <CLI/CLI.hpp> <Eigen/Dense> <yaml-cpp/yaml.h>
  <nlohmann/json.hpp> <string> <vector>)
# estimate --closed-loop (issue 10): the plant with the controller in its servo cycle.
target_link_libraries(hexapose_commands PUBLIC hexapose::experiments)
# hexapose commission (issue 9, H8): the identification library.
target_link_libraries(hexapose_commands PUBLIC hexapose::commission)
add_executable(hexapose hexapose.cpp)
target_link_libraries(hexapose PRIVATE hexapose_commands)
install(TARGETS hexapose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Where the binary finds the shipped config/ and plot scripts (apps/commands/common.cpp):
# installed, <exe>/../share/hexapose/{config,plots}; in the build tree, the source tree named
# by this marker beside the binary (never installed, so an installed binary cannot reach
# back into the sources).
file(GENERATE OUTPUT "$<TARGET_FILE_DIR:hexapose>/hexapose-source-dir.txt" CONTENT "${PROJECT_SOURCE_DIR}\n")

# fk-bench (issue 3): the counting allocator, the peer solvers, and the build flags it prints.
target_sources(hexapose_commands PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/alloc_count.cpp)
target_link_libraries(hexapose_commands PUBLIC hexapose::fk_peers)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_type)
target_compile_definitions(hexapose_commands PRIVATE $<$<BOOL:${HEXAPOSE_SANITIZE}>:HEXAPOSE_SANITIZE>
  HEXAPOSE_BUILD_FLAGS="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_type}}")
