file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stabilis/*.cpp)
add_executable(stabilis ${cli_sources})
target_link_libraries(stabilis PRIVATE stabilis_core CLI11::CLI11 fmt::fmt)
stabilis_warnings(stabilis)
stabilis_unity(stabilis)  # CLI11 in every subcommand (cmake/StabilisBuildSpeed.cmake)

if(STABILIS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

add_subdirectory(examples)
