# Hardening options (issue #8), both OFF by default so that the release build is unchanged.
#
# STABILIS_SANITIZE: compile and link every target of the project (library, CLI, tests, examples)
# with AddressSanitizer + UndefinedBehaviorSanitizer. UB is fatal (-fno-sanitize-recover), so a
# finding fails the test that triggers it. -O1 keeps the run time bearable and the stack traces
# readable; it comes after CMAKE_CXX_FLAGS_<CONFIG> on the command line and so overrides -O3.
#   cmake -S . -B build-asan -DSTABILIS_SANITIZE=ON -DSTABILIS_BUILD_BENCHMARKS=OFF \
#         -DCMAKE_BUILD_TYPE=Release
#   export LSAN_OPTIONS=suppressions=$PWD/tests/hardening/lsan.supp  # libcln start-up allocation
#   ctest --test-dir build-asan -E ...                                 # see .ci/run for the selection
# The environment must be set while building too: gtest_discover_tests runs every test binary
# at build time, and the export tests run the freshly built CLI.
#
# STABILIS_BUILD_SOAK: also build tools/soak (the verifier soak test, tools/soak/run.sh).
option(STABILIS_SANITIZE "Build everything with -fsanitize=address,undefined (tests/hardening)" OFF)
option(STABILIS_BUILD_SOAK "Build the verifier soak program tools/soak" OFF)

if(STABILIS_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "STABILIS_SANITIZE needs GCC or Clang, not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # -g1: line tables and function names, enough for the sanitizers' stack traces, at a fraction of
  # the compile and link time of full debug information (CI builds this tree from scratch).
  set(STABILIS_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g1 -O1)
  add_compile_options(${STABILIS_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined)
  message(STATUS "Stabilis: sanitizers on (${STABILIS_SANITIZER_FLAGS})")
endif()

if(STABILIS_BUILD_SOAK)
  # Added before lib/ defines stabilis_core: target names in target_link_libraries are resolved
  # when the build system is generated, so the order does not matter.
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/soak ${PROJECT_BINARY_DIR}/tools/soak)
endif()
