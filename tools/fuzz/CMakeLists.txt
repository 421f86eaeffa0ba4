# Fuzz targets for the four input readers of Stabilis (see README.md in this folder).
#
# A standalone project, so that the sanitizer/coverage flags never touch the main build:
#   cmake -S tools/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
#   cmake --build build-fuzz -j1
# Needs clang (libFuzzer ships with it). The library sources below are compiled with
# -fsanitize=fuzzer-no-link,address,undefined; the targets link with -fsanitize=fuzzer.
cmake_minimum_required(VERSION 3.25)
project(StabilisFuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE FuzzSanitize CACHE STRING "Build type (flags are set below)" FORCE)
endif()

get_filename_component(STABILIS_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
include(${STABILIS_ROOT}/cmake/StabilisDependencies.cmake)

set(STABILIS_FUZZ_SANITIZERS address,undefined)
set(STABILIS_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    -ffunction-sections -fdata-sections)

# The library sources the four readers need: lib/stabilis/model/*.cpp (spec, expression, YAML
# helpers, SHA-256, Matrix Market, ...) and lib/stabilis/report/*.cpp (design.json, JSON
# values). They go into a static library, so each target links only the objects it references.
# The design.json target reads and writes the whole DesignArtifact, whose enums are named by the
# ToString/StringTo functions beside their types in analysis/, design/ and certify/: those six
# sources come too. Their objects also hold the algorithms (Ceres, NLopt, LAPACK, the Lyapunov
# solvers...), which the readers never call: with -ffunction-sections and --gc-sections the
# linker drops them, and with them their references to those libraries.
file(GLOB STABILIS_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
  ${STABILIS_ROOT}/lib/stabilis/model/*.cpp
  ${STABILIS_ROOT}/lib/stabilis/report/*.cpp)
list(APPEND STABILIS_FUZZ_LIB_SOURCES
  ${STABILIS_ROOT}/lib/stabilis/analysis/spectrum.cpp
  ${STABILIS_ROOT}/lib/stabilis/certify/certificate.cpp
  ${STABILIS_ROOT}/lib/stabilis/certify/sampled_certificate.cpp
  ${STABILIS_ROOT}/lib/stabilis/design/controller_spec.cpp
  ${STABILIS_ROOT}/lib/stabilis/design/pick.cpp
  ${STABILIS_ROOT}/lib/stabilis/design/pole_placement.cpp)

add_library(stabilis_fuzz_readers STATIC ${STABILIS_FUZZ_LIB_SOURCES})
target_include_directories(stabilis_fuzz_readers PUBLIC ${STABILIS_ROOT}/lib)
target_compile_definitions(stabilis_fuzz_readers PUBLIC STABILIS_VERSION="fuzz")
target_compile_options(stabilis_fuzz_readers PRIVATE
  -fsanitize=fuzzer-no-link,${STABILIS_FUZZ_SANITIZERS} ${STABILIS_FUZZ_FLAGS})
target_link_libraries(stabilis_fuzz_readers
  PUBLIC Eigen3::Eigen PkgConfig::GINAC nlohmann_json::nlohmann_json yaml-cpp OpenSSL::Crypto Boost::headers fmt::fmt
         Ceres::ceres NLopt::nlopt)

foreach(target spec expression matrix_market design_json npy)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE
    -fsanitize=fuzzer,${STABILIS_FUZZ_SANITIZERS} ${STABILIS_FUZZ_FLAGS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,${STABILIS_FUZZ_SANITIZERS}
                      -Wl,--gc-sections -Wl,-z,start-stop-gc)
  target_link_libraries(fuzz_${target} PRIVATE stabilis_fuzz_readers)
endforeach()

# tests/fuzz_regressions/fuzz_regressions_test.cpp (part of the main test suite, where it links
# stabilis_core) built here as well, against the sanitized readers: a compile check, and a way to
# run the regression inputs under ASan/UBSan (build-fuzz/fuzz_regressions_test).
option(STABILIS_FUZZ_REGRESSION_TEST "Build the fuzz regression test with sanitizers" ON)
if(STABILIS_FUZZ_REGRESSION_TEST)
  find_package(GTest REQUIRED)
  add_executable(fuzz_regressions_test ${STABILIS_ROOT}/tests/fuzz_regressions/fuzz_regressions_test.cpp)
  target_compile_options(fuzz_regressions_test PRIVATE
    -fsanitize=${STABILIS_FUZZ_SANITIZERS} ${STABILIS_FUZZ_FLAGS} -Wall -Wextra -Wpedantic)
  target_compile_definitions(fuzz_regressions_test PRIVATE STABILIS_SOURCE_DIR="${STABILIS_ROOT}")
  target_link_options(fuzz_regressions_test PRIVATE -fsanitize=${STABILIS_FUZZ_SANITIZERS}
                      -Wl,--gc-sections -Wl,-z,start-stop-gc)
  target_link_libraries(fuzz_regressions_test PRIVATE stabilis_fuzz_readers GTest::gtest GTest::gtest_main)
endif()
