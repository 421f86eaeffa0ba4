cmake_minimum_required(VERSION 3.25)
project(Stabilis VERSION 0.1.0 DESCRIPTION "Design and certification of controllers for nonlinear plants"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STABILIS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STABILIS_BUILD_BENCHMARKS "Build tools/bench" ON)
option(STABILIS_BUILD_PYTHON "Build the Python package (python/; pybind11 and numpy from Debian)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StabilisDependencies)
include(StabilisWarnings)
include(StabilisSanitizers)
include(StabilisBuildSpeed)

if(STABILIS_BUILD_TESTS)
  enable_testing()  # before tools/: the embedding example registers a test
endif()
add_subdirectory(lib)
add_subdirectory(tools)
if(STABILIS_BUILD_PYTHON AND NOT STABILIS_SANITIZE)
  # Not under the sanitizers: a CPython extension would need the sanitizer runtime preloaded into
  # the interpreter; the library it binds is what the sanitized suite covers.
  add_subdirectory(python)
endif()
include(StabilisInstall)
if(STABILIS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
