# The core library: every module under lib/stabilis/ except runtime (header-only, its own target).
set(STABILIS_MODULES linalg model analysis design certify homotopy sim report pipeline)
set(core_sources)
foreach(module IN LISTS STABILIS_MODULES)
  file(GLOB_RECURSE module_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stabilis/${module}/*.cpp)
  list(APPEND core_sources ${module_sources})
endforeach()

# Shared, so that an installed Stabilis::core carries only its public dependencies (Eigen,
# GiNaC, nlohmann_json, and Boost's header-only interval arithmetic, which certify/region.hpp
# holds through certify/interval_eval.hpp) into a consumer's link line; the solvers stay private.
add_library(stabilis_core SHARED ${core_sources})
set_target_properties(stabilis_core PROPERTIES EXPORT_NAME core OUTPUT_NAME stabilis
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
add_library(Stabilis::core ALIAS stabilis_core)
# Eigen's decompositions, compiled once (linalg/dense.hpp): units of their own in the unity build,
# so that they compile side by side with the rest.
set_source_files_properties(stabilis/linalg/dense_instantiations_real.cpp
  stabilis/linalg/dense_instantiations_complex.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(stabilis_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_include_directories(stabilis_core SYSTEM PRIVATE ${LAPACKE_INCLUDE_DIR})
target_compile_definitions(stabilis_core PUBLIC STABILIS_VERSION="${PROJECT_VERSION}")
target_link_libraries(stabilis_core
  PUBLIC Eigen3::Eigen PkgConfig::GINAC nlohmann_json::nlohmann_json Boost::headers
  PRIVATE yaml-cpp stabilis_arb stabilis_dsdp Ceres::ceres NLopt::nlopt PkgConfig::IPOPT stabilis_suitesparse
          ${LAPACKE_LIBRARY} LAPACK::LAPACK BLAS::BLAS fmt::fmt Threads::Threads OpenSSL::Crypto
          SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
          SUNDIALS::sunlinsoldense_shared)
stabilis_warnings(stabilis_core)
stabilis_unity(stabilis_core)  # cmake/StabilisBuildSpeed.cmake
stabilis_precompile(stabilis_core HEADERS [["stabilis/linalg/dense.hpp"]] <ginac/ginac.h>
  <nlohmann/json.hpp> <algorithm> <cmath> <complex> <functional> <map> <memory> <optional> <sstream>
  <string> <vector>)

# The embedded runtime: header-only C++17, no dependencies (lib/stabilis/runtime).
add_library(stabilis_runtime INTERFACE)
add_library(Stabilis::runtime ALIAS stabilis_runtime)
set_target_properties(stabilis_runtime PROPERTIES EXPORT_NAME runtime)
target_include_directories(stabilis_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_compile_features(stabilis_runtime INTERFACE cxx_std_17)

# Optional loader of exported runtime JSON (desktop / ROS): runtime + nlohmann_json.
add_library(stabilis_runtime_json INTERFACE)
add_library(Stabilis::runtime_json ALIAS stabilis_runtime_json)
set_target_properties(stabilis_runtime_json PROPERTIES EXPORT_NAME runtime_json)
target_link_libraries(stabilis_runtime_json INTERFACE stabilis_runtime nlohmann_json::nlohmann_json)

target_link_libraries(stabilis_core PUBLIC stabilis_runtime)
