# The embedding example, built like firmware: only the runtime headers and the exported header,
# -fno-exceptions -fno-rtti, C++17. At build time the CLI designs the fuel cell, exports the
# gains and simulates the loop; the ctest replays the simulator's recorded measurements through
# the embedded controller and requires the simulator's commands bit for bit.
set(example_dir ${PROJECT_BINARY_DIR}/generated/embed_fuel_cell)
set(fuel_cell ${PROJECT_SOURCE_DIR}/problems/fuel_cell.yaml)
add_custom_command(
  OUTPUT ${example_dir}/fuel_cell.hpp ${example_dir}/trajectory.csv
  COMMAND ${CMAKE_COMMAND} -E make_directory ${example_dir}
  # psi = 38.2: the shift at which the paper's gains certify a region (stabilis tune --param psi).
  COMMAND $<TARGET_FILE:stabilis> design ${fuel_cell} --psi 38.2 -o ${example_dir}
  COMMAND $<TARGET_FILE:stabilis> export ${example_dir}/design.json --format cpp-header -o ${example_dir}/fuel_cell.hpp
  COMMAND $<TARGET_FILE:stabilis> simulate ${fuel_cell} --design ${example_dir}/design.json --seeds 2 -o ${example_dir}
  DEPENDS stabilis ${fuel_cell}
  COMMENT "Designing, exporting and simulating problems/fuel_cell.yaml for the embedding example")
add_custom_target(embed_fuel_cell_generated DEPENDS ${example_dir}/fuel_cell.hpp ${example_dir}/trajectory.csv)

add_executable(embed_fuel_cell main.cpp)
add_dependencies(embed_fuel_cell embed_fuel_cell_generated)
target_include_directories(embed_fuel_cell PRIVATE ${example_dir})
target_link_libraries(embed_fuel_cell PRIVATE stabilis_runtime)
target_compile_options(embed_fuel_cell PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(embed_fuel_cell PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
stabilis_warnings(embed_fuel_cell)
if(STABILIS_BUILD_TESTS)
  add_test(NAME example.embed_fuel_cell COMMAND embed_fuel_cell ${example_dir}/trajectory.csv)
  set_tests_properties(example.embed_fuel_cell PROPERTIES LABELS example)
endif()
