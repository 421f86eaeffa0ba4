# The homotopy controller built like firmware: only the runtime headers and the header that
# `stabilis export problems/<fold_scalar|mimo_example|induction_motor>.yaml --format cpp-header`
# generates at build time, -fno-exceptions -fno-rtti, C++17. The ctest closes the loop on the
# fold (root within 1e-6, lambda = 1, NaN measurement -> held command) and on the MIMO example
# (y -> 0, lambda = 1), and takes one fault-free step of the motor's controller (r_max = 2).
set(example_dir ${PROJECT_BINARY_DIR}/generated/embed_homotopy)
set(headers)
foreach(problem fold_scalar mimo_example induction_motor)
  set(spec ${PROJECT_SOURCE_DIR}/problems/${problem}.yaml)
  add_custom_command(
    OUTPUT ${example_dir}/${problem}.hpp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${example_dir}
    COMMAND $<TARGET_FILE:stabilis> export ${spec} --format cpp-header --sample-period 1e-4 -o ${example_dir}/${problem}.hpp
    DEPENDS stabilis ${spec}
    COMMENT "Exporting the homotopy controller of problems/${problem}.yaml for the embedding example")
  list(APPEND headers ${example_dir}/${problem}.hpp)
endforeach()
add_custom_target(embed_homotopy_generated DEPENDS ${headers})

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
