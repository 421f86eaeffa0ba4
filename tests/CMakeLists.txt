# One GoogleTest executable per module folder: tests/<module>/*_test.cpp -> test_<module>.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
# The fixtures, per module, whose shared set-up is a design (see gtest_discover_tests below).
set(STABILIS_SHARED_SETUP_SUITES_pipeline RobustFixture MovingPendulum)
set(STABILIS_SHARED_SETUP_SUITES_cli CartPole)
foreach(dir IN LISTS test_dirs)
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(module ${dir} NAME)
  file(GLOB module_tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT module_tests)
    continue()
  endif()
  add_executable(test_${module} ${module_tests})
  target_link_libraries(test_${module} PRIVATE stabilis_core GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
    STABILIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STABILIS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  stabilis_warnings(test_${module})
  if(STABILIS_SANITIZE)
    # The test code itself at -O0 (the library stays at the sanitizer build's -O1): the sanitized
    # test executables compile in a fraction of the time, and CI builds them from scratch.
    target_compile_options(test_${module} PRIVATE -O0)
  endif()
  if(module STREQUAL "cli" OR module STREQUAL "reports" OR module STREQUAL "pipeline")
    add_dependencies(test_${module} stabilis)  # these tests run the binary
  endif()
  stabilis_unity(test_${module})  # cmake/StabilisBuildSpeed.cmake
  # A suite whose SetUpTestSuite designs once (a fixture of several TEST_F) runs as one ctest entry:
  # discovered one test per process, each process would design again (43 s of ASan CPU per robust
  # fuel-cell design). Its tests still run and report one by one inside that entry.
  set(shared_setup_filter "")
  foreach(suite IN LISTS STABILIS_SHARED_SETUP_SUITES_${module})
    string(APPEND shared_setup_filter ":${suite}.*")
    add_test(NAME ${module}.${suite} COMMAND test_${module} --gtest_filter=${suite}.*)
    set_tests_properties(${module}.${suite} PROPERTIES LABELS ${module})
  endforeach()
  if(shared_setup_filter)
    string(SUBSTRING "${shared_setup_filter}" 1 -1 shared_setup_filter)
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${shared_setup_filter}"
                         PROPERTIES LABELS ${module})
  else()
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
  endif()
endforeach()

# The verifier's internal arithmetic is tested directly (tests/certify/verify_internal_test.cpp).
target_link_libraries(test_certify PRIVATE stabilis_arb)

# The runtime as a microcontroller build uses it: only its headers, -fno-exceptions -fno-rtti,
# C++17 (STYLE.md habit 8).
add_executable(runtime_freestanding_check runtime/freestanding_check.cpp)
target_link_libraries(runtime_freestanding_check PRIVATE stabilis_runtime)
target_compile_options(runtime_freestanding_check PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(runtime_freestanding_check PROPERTIES CXX_STANDARD 17)
stabilis_warnings(runtime_freestanding_check)
add_test(NAME runtime.freestanding COMMAND runtime_freestanding_check)
set_tests_properties(runtime.freestanding PROPERTIES LABELS runtime)

# Export round trip (tests/export): design + export of tests/export/fuel_cell_embedded.yaml at
# build time with the freshly built CLI; the C header must compile as strict C99 on its own.
set(export_dir ${PROJECT_BINARY_DIR}/generated/export)
set(export_spec ${CMAKE_CURRENT_SOURCE_DIR}/export/fuel_cell_embedded.yaml)
add_custom_command(
  OUTPUT ${export_dir}/design.json ${export_dir}/fuel_cell_embedded.h
         ${export_dir}/fuel_cell_embedded.hpp ${export_dir}/fuel_cell_embedded.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${export_dir}
  COMMAND $<TARGET_FILE:stabilis> design ${export_spec} -o ${export_dir}
  COMMAND $<TARGET_FILE:stabilis> export ${export_dir}/design.json --format c-header -o ${export_dir}/fuel_cell_embedded.h
  COMMAND $<TARGET_FILE:stabilis> export ${export_dir}/design.json --format cpp-header -o ${export_dir}/fuel_cell_embedded.hpp
  COMMAND $<TARGET_FILE:stabilis> export ${export_dir}/design.json --format json -o ${export_dir}/fuel_cell_embedded.json
  DEPENDS stabilis ${export_spec}
  COMMENT "Designing and exporting tests/export/fuel_cell_embedded.yaml")
add_custom_target(export_generated DEPENDS ${export_dir}/fuel_cell_embedded.hpp)

add_executable(export_c99_dump export/c99_dump.c ${export_dir}/fuel_cell_embedded.h)
set_target_properties(export_c99_dump PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(export_c99_dump PRIVATE ${export_dir})
target_compile_options(export_c99_dump PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(export_c99_dump PRIVATE m)
# The header is one of the export command's outputs: without this dependency, make runs that command
# for this target and for export_generated at once, and the two write design.json together.
add_dependencies(export_c99_dump export_generated)

target_include_directories(test_export PRIVATE ${export_dir})
target_link_libraries(test_export PRIVATE stabilis_runtime_json)
target_compile_definitions(test_export PRIVATE STABILIS_EXPORT_DIR="${export_dir}"
                           STABILIS_EXPORT_C99_DUMP="$<TARGET_FILE:export_c99_dump>")
add_dependencies(test_export export_generated export_c99_dump)

# Packaging: an outside project builds against the installed tree (tests/package).
add_test(NAME package.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/package-test
                 -DPYTHON=$<$<TARGET_EXISTS:stabilis_python>:${Python3_EXECUTABLE}>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 600)

# Tape code generation (tests/codegen): a generator program prints the fixture tapes as C++ at
# build time; test_codegen compiles that header and compares it with Tape::Evaluate bit for bit.
set(codegen_dir ${PROJECT_BINARY_DIR}/generated/codegen)
add_executable(generate_codegen_fixtures codegen/generate_codegen_fixtures.cpp)
target_link_libraries(generate_codegen_fixtures PRIVATE stabilis_core)
target_include_directories(generate_codegen_fixtures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
stabilis_warnings(generate_codegen_fixtures)
add_custom_command(
  OUTPUT ${codegen_dir}/codegen_fixtures_generated.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${codegen_dir}
  COMMAND generate_codegen_fixtures ${PROJECT_SOURCE_DIR} ${codegen_dir}/codegen_fixtures_generated.hpp
  DEPENDS generate_codegen_fixtures ${PROJECT_SOURCE_DIR}/problems/fold_scalar.yaml
          ${PROJECT_SOURCE_DIR}/problems/mimo_example.yaml ${PROJECT_SOURCE_DIR}/problems/induction_motor.yaml
          ${PROJECT_SOURCE_DIR}/problems/manipulator.yaml
  COMMENT "Generating C++ from the code-generation fixture tapes")
add_custom_target(codegen_generated DEPENDS ${codegen_dir}/codegen_fixtures_generated.hpp)
target_sources(test_codegen PRIVATE ${codegen_dir}/codegen_fixtures_generated.hpp)
target_include_directories(test_codegen PRIVATE ${codegen_dir})
add_dependencies(test_codegen codegen_generated)

# Sampled homotopy controller over exported model functions (tests/homotopy_runtime): the CLI
# exports the fold and the MIMO example (at Ts = 1 ms) and the motor cascade (at its spec's Ts,
# inner loop included) at build time; the closed-loop test includes the headers.
set(homotopy_export_dir ${PROJECT_BINARY_DIR}/generated/homotopy_runtime)
set(homotopy_export_headers)
foreach(problem fold_scalar mimo_example induction_motor_cascade)
  set(sample_period_flag --sample-period 1e-3)
  if(problem STREQUAL "induction_motor_cascade")
    set(sample_period_flag)
  endif()
  add_custom_command(
    OUTPUT ${homotopy_export_dir}/${problem}.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${homotopy_export_dir}
    COMMAND $<TARGET_FILE:stabilis> export ${PROJECT_SOURCE_DIR}/problems/${problem}.yaml --format cpp-header
            ${sample_period_flag} -o ${homotopy_export_dir}/${problem}.hpp
    DEPENDS stabilis ${PROJECT_SOURCE_DIR}/problems/${problem}.yaml
    COMMENT "Exporting the homotopy controller of problems/${problem}.yaml")
  list(APPEND homotopy_export_headers ${homotopy_export_dir}/${problem}.hpp)
endforeach()
add_custom_target(homotopy_export_generated DEPENDS ${homotopy_export_headers})
target_include_directories(test_homotopy_runtime PRIVATE ${homotopy_export_dir})
add_dependencies(test_homotopy_runtime homotopy_export_generated)
target_compile_definitions(test_homotopy_runtime PRIVATE STABILIS_HOMOTOPY_EXPORT_DIR="${homotopy_export_dir}")

# The Python package's suite (tests/python, pytest): one ctest test per file so that -j2 runs them
# side by side. Needs the extension (python/), so not in the sanitizer build.
if(TARGET stabilis_python)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test_file IN LISTS python_tests)
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${test_name} PROPERTIES LABELS python TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;STABILIS_CLI=$<TARGET_FILE:stabilis>;STABILIS_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  endforeach()
endif()
