# libFuzzer harnesses for every input parser (configure with -DGAITKIT_BUILD_FUZZ=ON and
# clang; scripts/fuzz does it in build-fuzz/ and runs them).
#
# The gaitkit library is compiled with -fsanitize=fuzzer-no-link,address,undefined (coverage
# instrumentation for libFuzzer, ASan, UBSan), each harness fuzz/fuzz_<name>.cpp is linked
# with -fsanitize=fuzzer,address,undefined. UBSan reports abort (-fno-sanitize-recover), so
# libFuzzer records them as crashes. Assertions stay on (no NDEBUG: Eigen's index checks,
# and _GLIBCXX_ASSERTIONS for the standard containers), whatever CMAKE_BUILD_TYPE says.
#
# Because the sanitizer flags are put on the gaitkit target itself, everything linking it
# in this build tree (tools, tests, benchmarks) gets the ASan/UBSan runtime as well; use a
# separate build directory for fuzzing (scripts/fuzz uses build-fuzz/ and builds only the
# fuzz targets).

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR
    "GAITKIT_BUILD_FUZZ needs clang (libFuzzer), the C++ compiler is ${CMAKE_CXX_COMPILER_ID} "
    "(${CMAKE_CXX_COMPILER}). Configure a separate build directory with "
    "-DCMAKE_CXX_COMPILER=clang++, e.g. scripts/fuzz.")
endif()

set(GAITKIT_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz build (with libFuzzer)")
set(GAITKIT_FUZZ_COMMON_FLAGS
  -g -O1 -fno-omit-frame-pointer -fno-sanitize-recover=all -UNDEBUG -D_GLIBCXX_ASSERTIONS)

# The library (and header code it instantiates): coverage + sanitizers.
target_compile_options(gaitkit PRIVATE
  -fsanitize=fuzzer-no-link,${GAITKIT_FUZZ_SANITIZERS} ${GAITKIT_FUZZ_COMMON_FLAGS})
target_link_options(gaitkit INTERFACE -fsanitize=${GAITKIT_FUZZ_SANITIZERS})

file(GLOB GAITKIT_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(GAITKIT_FUZZ_TARGETS)
foreach(src IN LISTS GAITKIT_FUZZ_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE
    -fsanitize=fuzzer,${GAITKIT_FUZZ_SANITIZERS} ${GAITKIT_FUZZ_COMMON_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${GAITKIT_FUZZ_SANITIZERS})
  target_link_libraries(${name} PRIVATE gaitkit)
  list(APPEND GAITKIT_FUZZ_TARGETS ${name})
endforeach()

# `cmake --build build-fuzz --target fuzz` builds the harnesses only.
add_custom_target(fuzz DEPENDS ${GAITKIT_FUZZ_TARGETS})
