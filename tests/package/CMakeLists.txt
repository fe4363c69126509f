# The installed package (issue 11): install into a fresh prefix in the build tree, then the
# consumers of tests/consumer, the README's C++ example and the installed binary against it.
# Release pass only: a sanitizer build's libraries need the sanitizer flags the consumer does not
# have. HEXAPOSE_README_EXAMPLE is the file whose `<!-- readme-example: cpp -->` block is tested.
# README.md is a configure dependency, so adding the marker re-runs the choice below.
if(HEXAPOSE_SANITIZE)
  return()
endif()
# HEXAPOSE_README_EXAMPLE (-D to override): README.md, whose C++ example follows the marker
# line `<!-- readme-example: cpp -->` (the test fails when the marker is missing).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/README.md")
if(NOT HEXAPOSE_README_EXAMPLE)
  set(HEXAPOSE_README_EXAMPLE "${PROJECT_SOURCE_DIR}/README.md")
endif()
set(_script "${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh")
set(_prefix "${CMAKE_CURRENT_BINARY_DIR}/prefix")
set(_work "${CMAKE_CURRENT_BINARY_DIR}/work")

add_test(NAME package.install COMMAND bash ${_script} install ${PROJECT_BINARY_DIR} ${_prefix})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP hexapose_installed)
add_test(NAME package.consumer_kinematics COMMAND bash ${_script} consumer ${_prefix} ${_work}/kinematics kinematics)
add_test(NAME package.consumer_fusion COMMAND bash ${_script} consumer ${_prefix} ${_work}/fusion fusion)
add_test(NAME package.readme_example COMMAND bash ${_script} readme ${_prefix} ${_work}/readme ${HEXAPOSE_README_EXAMPLE})
add_test(NAME package.installed_binary COMMAND bash ${_script} binary ${_prefix} ${_work}/binary)
add_test(NAME package.pkgconfig COMMAND bash ${_script} pkgconfig ${_prefix} ${_work}/pkgconfig)
set_tests_properties(package.consumer_kinematics package.consumer_fusion package.readme_example
  package.installed_binary package.pkgconfig PROPERTIES FIXTURES_REQUIRED hexapose_installed)
set_tests_properties(package.install package.consumer_kinematics package.consumer_fusion package.readme_example
  package.installed_binary package.pkgconfig PROPERTIES LABELS package TIMEOUT 300)
