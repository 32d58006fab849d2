find_package(GTest REQUIRED)
find_package(EXPAT REQUIRED)  # tests/test_mujoco_model.cpp: the exported MJCF is well-formed XML
include(GoogleTest)
# The helpers of tests/support, compiled once for all test executables.
add_library(gaitkit_test_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
target_include_directories(gaitkit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Locations compiled in (environment variables of the same names override them); on the
# source, not the target, so that the precompiled header is built with the flags every
# test executable has (GCC refuses a header built with other macros).
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp APPEND PROPERTY COMPILE_DEFINITIONS
  GAITKIT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAITKIT_TEST_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  GAITKIT_TEST_BIN_DIR="${PROJECT_BINARY_DIR}/tools")
target_link_libraries(gaitkit_test_support PUBLIC gaitkit GTest::gtest)
if(GAITKIT_PCH)  # one precompiled header for every test executable (REUSE_FROM below)
  target_precompile_headers(gaitkit_test_support PRIVATE
    <gtest/gtest.h> <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp>
    <algorithm> <array> <cmath> <filesystem> <functional> <map> <memory> <optional> <random> <regex> <set>
    <sstream> <string> <vector>)
endif()

# One test executable per tests/test_*.cpp, tests discovered by gtest.
file(GLOB GAITKIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS GAITKIT_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE gaitkit_test_support gaitkit GTest::gtest GTest::gtest_main)
  if(GAITKIT_PCH)
    target_precompile_headers(${name} REUSE_FROM gaitkit_test_support)
  endif()
  add_dependencies(${name} ${GAITKIT_TOOL_TARGETS})
  if(name STREQUAL "test_react")  # __float128 reference solution (GCC's libquadmath)
    target_link_libraries(${name} PRIVATE quadmath)
  endif()
  if(name STREQUAL "test_mujoco_model")  # a strict XML parser for the exported MJCF (libexpat1-dev)
    target_link_libraries(${name} PRIVATE EXPAT::EXPAT)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()

# The installed package works for a consumer: install into the build tree, then
# configure and build a tiny project against it.
add_test(NAME install_tree
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${PROJECT_BINARY_DIR}/install-test)
add_test(NAME consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B ${PROJECT_BINARY_DIR}/consumer-build
          -DCMAKE_PREFIX_PATH=${PROJECT_BINARY_DIR}/install-test -DCMAKE_BUILD_TYPE=Release)
add_test(NAME consumer_build COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR}/consumer-build)
add_test(NAME consumer_run COMMAND ${PROJECT_BINARY_DIR}/consumer-build/consumer)
set_tests_properties(consumer_configure PROPERTIES DEPENDS install_tree FIXTURES_SETUP consumer_cfg FIXTURES_REQUIRED consumer_inst)
set_tests_properties(install_tree PROPERTIES FIXTURES_SETUP consumer_inst)
set_tests_properties(consumer_build PROPERTIES FIXTURES_SETUP consumer_bin FIXTURES_REQUIRED consumer_cfg)
set_tests_properties(consumer_run PROPERTIES FIXTURES_REQUIRED consumer_bin)

# The identification study on a small case (lib/gaitkit/fit/README.md): one seed of every
# truth and push, 1 and 2 logs jointly; fails on any confident wrong value (exit 1).
find_program(GAITKIT_PYTHON3 python3)
if(GAITKIT_PYTHON3)
  add_test(NAME fit_study_quick
    COMMAND ${GAITKIT_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/fit-study --quick --build ${PROJECT_BINARY_DIR}
            -o ${PROJECT_BINARY_DIR}/fit-study-quick)
  # the longest test (52 s under ASan on 2 cores): scheduled first, so that it does not run
  # alone at the end of a fresh build's suite (no CTestCostData yet)
  set_tests_properties(fit_study_quick PROPERTIES TIMEOUT 600 COST 1000)
endif()
