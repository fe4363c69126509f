# LinuxCNC integration (issue 12), GPL-2.0-or-later (see LICENSE here): it builds against
# LinuxCNC's GPL headers. Two RTAPI modules over the C API:
#   hexaposekins        kinematics module, loads where genhexkins loads
#   hexapose_corrector  realtime HAL component running fusion::PoseCorrector every cycle
# Built when LinuxCNC's RTAPI/HAL headers are found (Debian: linuxcnc-uspace-dev).
find_path(LINUXCNC_INCLUDE_DIR NAMES rtapi.h hal.h kinematics.h PATHS /usr/include/linuxcnc NO_DEFAULT_PATH)
find_program(LINUXCNC_HALRUN halrun)
find_path(LINUXCNC_MODULE_DIR NAMES genhexkins.so PATHS /usr/lib/linuxcnc/modules NO_DEFAULT_PATH)
if(NOT LINUXCNC_INCLUDE_DIR)
  message(STATUS "hexapose: LinuxCNC integration skipped: RTAPI/HAL headers not found "
                 "(Debian: apt-get install linuxcnc-uspace-dev)")
  return()
endif()
if(HEXAPOSE_SANITIZE)
  # The modules are loaded into rtapi_app (and genhexkins into the test), which carry no
  # sanitizer runtime, so a sanitized module cannot load.
  message(STATUS "hexapose: LinuxCNC integration skipped under HEXAPOSE_SANITIZE (rtapi_app has no sanitizer runtime)")
  return()
endif()
message(STATUS "hexapose: LinuxCNC integration: headers ${LINUXCNC_INCLUDE_DIR}, halrun ${LINUXCNC_HALRUN}")
enable_language(C)

# An RTAPI module as halcompile/Makefile.modinc builds it for uspace: <name>.so, no prefix,
# the RTAPI defines; the static hexapose libraries inside are hidden (only the module's own
# C symbols are exported), so two modules never interpose each other's copies.
function(hexapose_rtapi_module name)
  add_library(${name} MODULE ${ARGN})
  set_target_properties(${name} PROPERTIES PREFIX "" C_STANDARD 99 C_EXTENSIONS ON)
  target_include_directories(${name} SYSTEM PRIVATE ${LINUXCNC_INCLUDE_DIR})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE RTAPI USPACE SIM _GNU_SOURCE realtime __MODULE__)
  target_compile_options(${name} PRIVATE -fno-fast-math -fno-unsafe-math-optimizations -Wno-unused-parameter -Wno-pedantic)
  target_link_libraries(${name} PRIVATE hexapose::capi m)
  target_link_options(${name} PRIVATE -Wl,--exclude-libs,ALL)
endfunction()

hexapose_rtapi_module(hexaposekins hexaposekins.c)
hexapose_rtapi_module(hexapose_corrector hexapose_corrector.c)

# Where `cmake --install` puts the modules: LinuxCNC loads them only from its own module
# directory (Debian: /usr/lib/linuxcnc/modules; give it as an absolute path to install there).
set(HEXAPOSE_LINUXCNC_MODULE_DIR "${CMAKE_INSTALL_LIBDIR}/linuxcnc/modules"
    CACHE PATH "Install directory of hexaposekins.so and hexapose_corrector.so")
install(TARGETS hexaposekins hexapose_corrector LIBRARY DESTINATION ${HEXAPOSE_LINUXCNC_MODULE_DIR} COMPONENT linuxcnc)

if(HEXAPOSE_BUILD_TESTS)
  enable_testing()
  # hexaposekins against genhexkins, both loaded by a test program that provides the few
  # HAL/RTAPI functions they import (no rtapi_app needed).
  add_executable(hexapose_kins_compare tests/kins_compare.cpp tests/fake_hal.cpp)
  set_target_properties(hexapose_kins_compare PROPERTIES ENABLE_EXPORTS ON)
  target_link_libraries(hexapose_kins_compare PRIVATE hexapose::capi ${CMAKE_DL_LIBS})
  add_dependencies(hexapose_kins_compare hexaposekins)
  if(LINUXCNC_MODULE_DIR)
    add_test(NAME linuxcnc.kins_vs_genhexkins
      COMMAND hexapose_kins_compare $<TARGET_FILE:hexaposekins> ${LINUXCNC_MODULE_DIR}/genhexkins.so
              ${CMAKE_CURRENT_SOURCE_DIR}/config/genhexkins-default.yaml ${PROJECT_SOURCE_DIR}/config/hexapods/machine-tool.yaml)
    set_tests_properties(linuxcnc.kins_vs_genhexkins PROPERTIES LABELS linuxcnc TIMEOUT 120)
  endif()

  # A real halrun session: threads at 1 kHz, hexapose_corrector between streamer and sampler
  # on a simulate record, compared sample for sample with the C API replay (hal_replay).
  add_executable(hexapose_hal_replay tests/hal_replay.cpp)
  target_include_directories(hexapose_hal_replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(hexapose_hal_replay PRIVATE hexapose::capi)
  if(LINUXCNC_HALRUN AND LINUXCNC_MODULE_DIR AND TARGET hexapose)
    add_test(NAME linuxcnc.halrun_corrector
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/halrun_corrector_test.sh $<TARGET_FILE:hexapose>
              $<TARGET_FILE:hexapose_hal_replay> $<TARGET_FILE:hexapose_corrector> ${LINUXCNC_MODULE_DIR} ${PROJECT_SOURCE_DIR}
              $<TARGET_FILE:hexaposekins>)
    # one HAL session at a time on this machine: HAL's shared memory is global
    set_tests_properties(linuxcnc.halrun_corrector PROPERTIES LABELS linuxcnc TIMEOUT 300 SKIP_RETURN_CODE 77
      RESOURCE_LOCK linuxcnc_hal)
    add_dependencies(hexapose_hal_replay hexapose_corrector hexaposekins)
  endif()
endif()
