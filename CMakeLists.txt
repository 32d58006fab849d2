cmake_minimum_required(VERSION 3.22)
project(gaitkit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAITKIT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(GAITKIT_BUILD_TESTS "Build the test suite" ON)
option(GAITKIT_BUILD_BENCH "Build the benchmarks" ON)
option(GAITKIT_BUILD_FUZZ "Build libFuzzer harnesses (clang only)" OFF)

if(GAITKIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(valijson REQUIRED)
find_package(Ceres REQUIRED)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)  # libmujoco-dev 2.2.2 (needs libqhull-dev, libopengl-dev)
find_package(Threads REQUIRED)

add_subdirectory(lib)
add_subdirectory(tools)

if(GAITKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GAITKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GAITKIT_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# Package export: find_package(gaitkit) -> gaitkit::gaitkit
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/gaitkitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gaitkitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitkit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gaitkitConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(EXPORT gaitkitTargets NAMESPACE gaitkit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitkit)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gaitkitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/gaitkitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitkit)
install(DIRECTORY schemas/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gaitkit/schemas)
