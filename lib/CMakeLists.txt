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
target_link_libraries(gaitkit
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE valijson Ceres::ceres urdfdom::urdfdom_model)
set_target_properties(gaitkit PROPERTIES POSITION_INDEPENDENT_CODE ON)
install(TARGETS gaitkit EXPORT gaitkitTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY gaitkit/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gaitkit FILES_MATCHING PATTERN "*.h")
