# Every dependency is a Debian 12 package installed by tools/setup.sh.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(SUNDIALS REQUIRED)
find_package(Boost REQUIRED)
find_package(BLAS REQUIRED)
find_package(LAPACK REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# SuiteSparse 5.12 ships no CMake config on Debian 12: find UMFPACK and friends by hand.
find_path(SUITESPARSE_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(stabilis_suitesparse INTERFACE)
target_include_directories(stabilis_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(stabilis_suitesparse INTERFACE ${UMFPACK_LIBRARY} ${AMD_LIBRARY}
                      ${SUITESPARSECONFIG_LIBRARY})

find_path(LAPACKE_INCLUDE_DIR lapacke.h REQUIRED)
find_library(LAPACKE_LIBRARY lapacke REQUIRED)

# Arb ball arithmetic (libflint-arb-dev, on FLINT): the independent verifier's enclosures. Debian
# 12 ships neither a pkg-config file nor a CMake config for it.
find_path(ARB_INCLUDE_DIR arb.h REQUIRED)
find_library(ARB_LIBRARY flint-arb REQUIRED)
find_library(FLINT_LIBRARY flint REQUIRED)
add_library(stabilis_arb INTERFACE)
target_include_directories(stabilis_arb SYSTEM INTERFACE ${ARB_INCLUDE_DIR})
target_link_libraries(stabilis_arb INTERFACE ${ARB_LIBRARY} ${FLINT_LIBRARY})

# DSDP 5.8 (libdsdp-dev), the semidefinite programs of the robust certificate's common Lyapunov
# search (certify/common_lyapunov.hpp). No pkg-config file or CMake config either.
find_path(DSDP_INCLUDE_DIR dsdp5.h PATH_SUFFIXES dsdp REQUIRED)
find_library(DSDP_LIBRARY dsdp REQUIRED)
add_library(stabilis_dsdp INTERFACE)
target_include_directories(stabilis_dsdp SYSTEM INTERFACE ${DSDP_INCLUDE_DIR})
target_link_libraries(stabilis_dsdp INTERFACE ${DSDP_LIBRARY} LAPACK::LAPACK BLAS::BLAS)
