# Python bindings (issue 11): the extension module `hexapose` (pybind11, numpy arrays in and
# out) over the kinematics, the controller (fusion), the simulator (sim) and the io readers.
# Python is Debian's /usr/bin/python3 (never a pyenv/virtualenv python found on PATH); the
# module is built into <build>/python/ (import it with PYTHONPATH=<build>/python) and
# installed into HEXAPOSE_PYTHON_INSTALL_DIR under the install prefix.

# ASan/UBSan objects need the sanitizer runtime preloaded into the interpreter: skip there.
if(HEXAPOSE_SANITIZE)
  message(STATUS "hexapose python: skipped (HEXAPOSE_SANITIZE=ON; ASan would have to be preloaded into python3)")
  return()
endif()

set(HEXAPOSE_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python interpreter the bindings are built for")
if(NOT EXISTS "${HEXAPOSE_PYTHON}")
  message(STATUS "hexapose python: skipped (${HEXAPOSE_PYTHON} not found)")
  return()
endif()
set(Python_EXECUTABLE "${HEXAPOSE_PYTHON}")
set(PYTHON_EXECUTABLE "${HEXAPOSE_PYTHON}")
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python_FOUND)
  message(STATUS "hexapose python: skipped (no Python development files for ${HEXAPOSE_PYTHON}: python3-dev)")
  return()
endif()
# pybind11 sees Python_FOUND and uses the FindPython mode with this interpreter.
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "hexapose python: skipped (pybind11 not found: install pybind11-dev)")
  return()
endif()
execute_process(COMMAND "${Python_EXECUTABLE}" -c "import numpy" RESULT_VARIABLE _numpy_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _numpy_rc EQUAL 0)
  message(STATUS "hexapose python: skipped (numpy not importable by ${Python_EXECUTABLE}: python3-numpy)")
  return()
endif()

file(GLOB _python_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
pybind11_add_module(hexapose_python MODULE ${_python_sources})
set_target_properties(hexapose_python PROPERTIES OUTPUT_NAME hexapose LIBRARY_OUTPUT_DIRECTORY
                                                 "${CMAKE_CURRENT_BINARY_DIR}")
# The libraries are position independent (hexapose_module and apps/CMakeLists.txt say so),
# as a static library linked into this shared object must be.
target_link_libraries(hexapose_python PRIVATE hexapose::io hexapose::experiments)
target_compile_definitions(hexapose_python PRIVATE HEXAPOSE_PYTHON_VERSION="${PROJECT_VERSION}")
message(STATUS "hexapose python: module for ${Python_EXECUTABLE} (Python ${Python_VERSION}, pybind11 ${pybind11_VERSION})")

# Install: the site directory Debian's python3 searches for this prefix. Its posix_local
# scheme gives <prefix>/local/lib/python3.X/dist-packages for prefix /usr, which is
# /usr/local/lib/python3.X/dist-packages: exactly lib/python3.X/dist-packages under the
# default prefix /usr/local, on sys.path of /usr/bin/python3.
set(HEXAPOSE_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Install folder of the Python module, relative to CMAKE_INSTALL_PREFIX")
if(BUILD_SHARED_LIBS)
  # With shared hexapose libraries the installed module finds them relative to itself.
  file(RELATIVE_PATH _to_libdir "${CMAKE_INSTALL_PREFIX}/${HEXAPOSE_PYTHON_INSTALL_DIR}"
       "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}")
  set_target_properties(hexapose_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_to_libdir}")
endif()
install(TARGETS hexapose_python LIBRARY DESTINATION "${HEXAPOSE_PYTHON_INSTALL_DIR}" COMPONENT python)

# Tests: one ctest per tests/python/test_*.py, run by Debian's pytest. Any non-zero exit
# fails the test, pytest's 5 ("no tests collected") included.
if(HEXAPOSE_BUILD_TESTS)
  enable_testing()  # the top level enables testing only after adding this folder
  execute_process(COMMAND "${Python_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE _pytest_rc OUTPUT_QUIET
                  ERROR_QUIET)
  if(NOT _pytest_rc EQUAL 0)
    message(STATUS "hexapose python: tests skipped (pytest not importable: python3-pytest)")
  else()
    file(GLOB _python_tests CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/tests/python/test_*.py")
    foreach(_test ${_python_tests})
      get_filename_component(_name ${_test} NAME_WE)
      add_test(NAME python.${_name} COMMAND "${Python_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                                         "--basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${_name}" "${_test}")
      set_tests_properties(python.${_name} PROPERTIES TIMEOUT 300 ENVIRONMENT
        "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;HEXAPOSE_EXE=$<TARGET_FILE:hexapose>;HEXAPOSE_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    endforeach()
    # The fk figure's script, briefly (as the C++ benchmarks run in CI), so it cannot rot.
    add_test(NAME python.bench_fk.brief COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/bench_fk.py"
                                               --rows 2000 --repeats 1)
    set_tests_properties(python.bench_fk.brief PROPERTIES TIMEOUT 120 ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
