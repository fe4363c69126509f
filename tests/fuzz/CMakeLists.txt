# libFuzzer targets for every reader and the command line (issue 14), built in the hexapose
# tree itself when it is configured with -DHEXAPOSE_FUZZ=ON (clang; the whole tree is then built
# with AddressSanitizer + UndefinedBehaviorSanitizer):
#   CXX=clang++ cmake -S . -B build/fuzz -G Ninja -DHEXAPOSE_FUZZ=ON && cmake --build build/fuzz --target fuzz_all
# scripts/fuzz.sh does this and runs each target; scripts/run-tests.sh builds them in its
# sanitizer tree beside the test suites. Each target's binary and the list fuzz-targets.txt
# go to the top of the build tree.
get_filename_component(HEXAPOSE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

# Coverage instrumentation (what guides libFuzzer) on the code the targets exercise: the readers
# (hexapose_io), the commands' argument parsing, and the targets. Not on the numerical
# libraries: instrumented, the commissioning tests ran four times slower under the sanitizers
# (Identify.ExactDataThroughTheBandLimitSlow 550 s against 138 s), for coverage no fuzzer reaches.
set(HEXAPOSE_FUZZ_COVERAGE -fsanitize=fuzzer-no-link)
target_compile_options(hexapose_io PRIVATE ${HEXAPOSE_FUZZ_COVERAGE})
target_compile_options(hexapose_commands PRIVATE ${HEXAPOSE_FUZZ_COVERAGE})

set(HEXAPOSE_FUZZ_TARGETS)
function(hexapose_fuzz_target name source)
  add_executable(${name} ${source} ${ARGN})
  target_compile_options(${name} PRIVATE ${HEXAPOSE_FUZZ_COVERAGE})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${HEXAPOSE_ROOT}/apps)
  target_link_libraries(${name} PRIVATE hexapose::io)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE HEXAPOSE_SOURCE_DIR="${HEXAPOSE_ROOT}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
  set(HEXAPOSE_FUZZ_TARGETS ${HEXAPOSE_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

# The pose / lengths / IMU readers of apps/commands/common.cpp, compiled once.
add_library(hexapose_fuzz_apps_common STATIC ${HEXAPOSE_ROOT}/apps/commands/common.cpp)
target_link_libraries(hexapose_fuzz_apps_common PUBLIC hexapose::io)
target_compile_options(hexapose_fuzz_apps_common PRIVATE ${HEXAPOSE_FUZZ_COVERAGE})

# CSV: one target per column layout the tools take (csv_fuzz.cpp lists them).
set(_layouts pose lengths imu accel position columns)
list(LENGTH _layouts _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE ${_last})
  list(GET _layouts ${_i} _layout)
  hexapose_fuzz_target(fuzz_csv_${_layout} csv_fuzz.cpp)
  target_link_libraries(fuzz_csv_${_layout} PRIVATE hexapose_fuzz_apps_common)
  target_compile_definitions(fuzz_csv_${_layout} PRIVATE HEXAPOSE_FUZZ_LAYOUT=${_i})
endforeach()

# YAML: geometry, sensor, scenario, bias, and the machine file once its reader exists.
set(_yamls geometry sensor scenario bias)
if(EXISTS "${HEXAPOSE_ROOT}/apps/io/src/machine_yaml.cpp")
  list(APPEND _yamls machine)
endif()
list(LENGTH _yamls _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE ${_last})
  list(GET _yamls ${_i} _yaml)
  hexapose_fuzz_target(fuzz_yaml_${_yaml} yaml_fuzz.cpp)
  target_compile_definitions(fuzz_yaml_${_yaml} PRIVATE HEXAPOSE_FUZZ_YAML=${_i})
endforeach()

hexapose_fuzz_target(fuzz_peer_nga peer_nga_fuzz.cpp)

# The command line: the real subcommand table, parsed but never run. fuzz_cli links the
# `hexapose` command's objects (apps/CMakeLists.txt: hexapose_commands) and compiles its
# apps/hexapose.cpp with main renamed, so libFuzzer's main runs.
hexapose_fuzz_target(fuzz_cli cli_fuzz.cpp ${HEXAPOSE_ROOT}/apps/hexapose.cpp)
set_source_files_properties(${HEXAPOSE_ROOT}/apps/hexapose.cpp TARGET_DIRECTORY fuzz_cli
  PROPERTIES COMPILE_DEFINITIONS main=hexapose_cli_main)
target_link_libraries(fuzz_cli PRIVATE hexapose_commands)

add_custom_target(fuzz_all DEPENDS ${HEXAPOSE_FUZZ_TARGETS})
file(WRITE "${CMAKE_BINARY_DIR}/fuzz-targets.txt" "")
foreach(_t ${HEXAPOSE_FUZZ_TARGETS})
  file(APPEND "${CMAKE_BINARY_DIR}/fuzz-targets.txt" "${_t}\n")
endforeach()
