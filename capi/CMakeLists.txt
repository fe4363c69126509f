# hexapose::capi: the C API (hexapose/c_api.h, plain C99) over kinematics, fusion and the io
# readers; what a C controller (for example the LinuxCNC component) links.
enable_language(C)
hexapose_module(NAME capi PUBLIC_LIBS hexapose::kinematics hexapose::fusion PRIVATE_LIBS hexapose::io)
target_compile_definitions(hexapose_capi PRIVATE
  HEXAPOSE_VERSION="${PROJECT_VERSION}"
  HEXAPOSE_INSTALL_CONFIG_DIR="${CMAKE_INSTALL_FULL_DATADIR}/hexapose/config"
  HEXAPOSE_SOURCE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
hexapose_install_module(capi DEPENDS kinematics imu fusion io sim)

if(HEXAPOSE_BUILD_TESTS)
  # The C program of tests/capi: compiled as C99, so the header is proven to be plain C.
  enable_testing()
  add_executable(hexapose_capi_c_test ${PROJECT_SOURCE_DIR}/tests/capi/c_api_program.c)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/capi/c_api_program.c PROPERTIES LANGUAGE C)
  set_target_properties(hexapose_capi_c_test PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_link_libraries(hexapose_capi_c_test PRIVATE hexapose::capi m)
  add_test(NAME capi.c_program COMMAND hexapose_capi_c_test ${PROJECT_SOURCE_DIR}/config/hexapods/machine-tool.yaml
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
