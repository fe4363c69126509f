# libFuzzer targets for every reader and the command line (issue 14). A project of its own,
# configured with clang, so the main build stays untouched:
#   CXX=clang++ cmake -S tests/fuzz -B build/fuzz -G Ninja && cmake --build build/fuzz
# (scripts/fuzz.sh does this and runs each target). The hexapose tree is added as a
# subproject without its tests and benchmarks, every source instrumented for coverage and
# built with AddressSanitizer + UndefinedBehaviorSanitizer.
cmake_minimum_required(VERSION 3.22)
project(hexapose_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): configure with CXX=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Fuzz)
endif()
set(CMAKE_CXX_FLAGS_FUZZ "-O1 -gline-tables-only")

set(HEXAPOSE_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(HEXAPOSE_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(HEXAPOSE_SANITIZE OFF CACHE BOOL "" FORCE)
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
# As the main sanitizer build (CMakeLists.txt): every object agrees with the static libceres.a
# on Eigen's allocator.
add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)

get_filename_component(HEXAPOSE_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
add_subdirectory("${HEXAPOSE_ROOT}" hexapose EXCLUDE_FROM_ALL)
# Imported targets are scoped to the directory that found them: find again what fuzz_cli links.
list(APPEND CMAKE_MODULE_PATH "${HEXAPOSE_ROOT}/cmake")
find_package(Ceres 2.1 REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS kinsol nvecserial sunmatrixdense sunlinsoldense)
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the hexapose command writes its JSON with it (fuzz_cli links the command)

set(HEXAPOSE_FUZZ_TARGETS)
function(hexapose_fuzz_target name source)
  add_executable(${name} ${source} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${HEXAPOSE_ROOT}/apps)
  target_link_libraries(${name} PRIVATE hexapose::io)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE HEXAPOSE_SOURCE_DIR="${HEXAPOSE_ROOT}")
  set(HEXAPOSE_FUZZ_TARGETS ${HEXAPOSE_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

# The pose / lengths / IMU readers of apps/commands/common.cpp, compiled once.
add_library(hexapose_fuzz_apps_common STATIC ${HEXAPOSE_ROOT}/apps/commands/common.cpp)
target_link_libraries(hexapose_fuzz_apps_common PUBLIC hexapose::io)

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

# The command line: the real subcommand table, parsed but never run. fuzz_cli takes the
# `hexapose` target's own sources, definitions and libraries (apps/CMakeLists.txt is the
# authority), with the main of apps/hexapose.cpp renamed so libFuzzer's main runs.
get_target_property(_app_dir hexapose SOURCE_DIR)
get_target_property(_app_sources hexapose SOURCES)
get_target_property(_app_defs hexapose COMPILE_DEFINITIONS)
get_target_property(_app_includes hexapose INCLUDE_DIRECTORIES)
get_target_property(_app_libs hexapose LINK_LIBRARIES)
set(_cli_sources)
foreach(_src ${_app_sources})
  if(NOT IS_ABSOLUTE "${_src}")
    set(_src "${_app_dir}/${_src}")
  endif()
  list(APPEND _cli_sources "${_src}")
endforeach()
hexapose_fuzz_target(fuzz_cli cli_fuzz.cpp ${_cli_sources})
set_source_files_properties(${_app_dir}/hexapose.cpp PROPERTIES COMPILE_DEFINITIONS main=hexapose_cli_main)
target_compile_definitions(fuzz_cli PRIVATE ${_app_defs})
target_include_directories(fuzz_cli PRIVATE ${_app_includes})
target_link_libraries(fuzz_cli PRIVATE ${_app_libs})

add_custom_target(fuzz_all DEPENDS ${HEXAPOSE_FUZZ_TARGETS})
file(WRITE "${CMAKE_BINARY_DIR}/fuzz-targets.txt" "")
foreach(_t ${HEXAPOSE_FUZZ_TARGETS})
  file(APPEND "${CMAKE_BINARY_DIR}/fuzz-targets.txt" "${_t}\n")
endforeach()
