# The homotopy controller built like firmware: only the runtime headers and the header that
# `stabilis export problems/fold_scalar.yaml --format cpp-header` generates at build time,
# -fno-exceptions -fno-rtti, C++17. The ctest closes the loop on the fold plant x' = u (exact
# under the zero-order hold) and requires the real root of x^3 - x + 1 within 1e-6, lambda = 1,
# and a held command with kFaultNonFiniteInput for a NaN measurement.
set(example_dir ${PROJECT_BINARY_DIR}/generated/embed_homotopy)
set(fold ${PROJECT_SOURCE_DIR}/problems/fold_scalar.yaml)
add_custom_command(
  OUTPUT ${example_dir}/fold_scalar.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${example_dir}
  COMMAND $<TARGET_FILE:stabilis> export ${fold} --format cpp-header --sample-period 1e-3 -o ${example_dir}/fold_scalar.hpp
  DEPENDS stabilis ${fold}
  COMMENT "Exporting the homotopy controller of problems/fold_scalar.yaml for the embedding example")
add_custom_target(embed_homotopy_generated DEPENDS ${example_dir}/fold_scalar.hpp)

add_executable(embed_homotopy main.cpp)
add_dependencies(embed_homotopy embed_homotopy_generated)
target_include_directories(embed_homotopy PRIVATE ${example_dir})
target_link_libraries(embed_homotopy PRIVATE stabilis_runtime)
target_compile_options(embed_homotopy PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(embed_homotopy PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
stabilis_warnings(embed_homotopy)
if(STABILIS_BUILD_TESTS)
  add_test(NAME example.embed_homotopy COMMAND embed_homotopy)
  set_tests_properties(example.embed_homotopy PROPERTIES LABELS "example;runtime")
endif()
