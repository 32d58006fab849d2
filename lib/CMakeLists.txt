file(GLOB_RECURSE GAITKIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gaitkit/*.cpp)
file(GLOB GAITKIT_SCHEMAS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schemas/*.schema.json)
set(SCHEMAS_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_schemas.cpp)
add_custom_command(OUTPUT ${SCHEMAS_CPP}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${PROJECT_SOURCE_DIR}/schemas -DOUT=${SCHEMAS_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_schemas.cmake
  DEPENDS ${GAITKIT_SCHEMAS} ${PROJECT_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding JSON schemas")

# The version source is regenerated on every build (written only when it changes).
set(VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(gaitkit_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -DOUT=${VERSION_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${VERSION_CPP}
  COMMENT "Version string")

add_library(gaitkit ${GAITKIT_SOURCES} ${SCHEMAS_CPP} ${VERSION_CPP})
add_dependencies(gaitkit gaitkit_version)
add_library(gaitkit::gaitkit ALIAS gaitkit)
target_include_directories(gaitkit PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(gaitkit PRIVATE -Wall -Wextra -Wpedantic)
# The headers nearly every source includes, parsed once per build (CI time: a clean
# release + sanitizer build on 2 cores). GAITKIT_PCH=OFF builds without.
option(GAITKIT_PCH "Precompiled headers for the library and the tests" ON)
if(GAITKIT_PCH)
  target_precompile_headers(gaitkit PRIVATE
    <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp>
    <algorithm> <array> <cmath> <cstdint> <functional> <map> <memory> <optional> <sstream> <string> <vector>)
endif()
target_link_libraries(gaitkit
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE valijson Ceres::ceres urdfdom::urdfdom_model mujoco::mujoco)
# The version generated files record (one source, so that a version bump rebuilds only it).
set_source_files_properties(gaitkit/sim/mjcf_export.cpp PROPERTIES COMPILE_DEFINITIONS GAITKIT_VERSION="${PROJECT_VERSION}")
set_target_properties(gaitkit PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS gaitkit EXPORT gaitkitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY gaitkit/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gaitkit FILES_MATCHING PATTERN "*.h")

# The build in sweep fingerprints (sim/sweep_part.h): the project version and the git
# revision at configure time (with -dirty for uncommitted changes; the version alone when
# the source is not a git checkout), in a generated source of their own (rewritten only
# when they change, so that nothing else recompiles).
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} describe --always --dirty --abbrev=12
  OUTPUT_VARIABLE GAITKIT_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE GAITKIT_GIT_RC)
if(NOT GAITKIT_GIT_RC EQUAL 0 OR GAITKIT_GIT_REVISION STREQUAL "")
  set(GAITKIT_GIT_REVISION "${PROJECT_VERSION}")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/build_info.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp @ONLY)
target_sources(gaitkit PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
