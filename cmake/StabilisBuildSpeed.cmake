# What makes a clean build cheaper (issue #19; tools/compile_times measures it), applied where it
# was measured to pay:
# - stabilis_precompile(TARGET HEADERS h...): a precompiled header for targets whose units parse
#   the same heavy headers — the library (Eigen, GiNaC, nlohmann::json) and the Python extension
#   (pybind11). -Winvalid-pch turns a header that cannot be used into a warning rather than a
#   silent fallback to parsing.
# - stabilis_unity(TARGET): CMake's unity batches (8 sources per unit) for the library, the CLI and
#   the test executables. What is left of a library unit once Eigen's decompositions are compiled
#   once (linalg/dense_instantiations_*.cpp, units of their own) and the headers precompiled is
#   mostly the same GiNaC, nlohmann::json and Eigen-expression code compiled again in each of ~100
#   units, 3-6 CPU s each; every subcommand includes CLI11, and CLI11 2.1 (Debian 12) is compiled
#   again, not only parsed, in each unit that includes it (about 3 CPU s per unit, which a
#   precompiled header does not avoid); every test unit instantiates GoogleTest and the same Eigen
#   expressions. The sanitizer build of .ci/run is a unity build of everything, with the same batches.
# STABILIS_FAST_BUILD=OFF turns all of this off: every unit is compiled on its own, which is how to
# check that each file includes what it uses, and the cheaper way to rebuild after editing one
# library file.
option(STABILIS_FAST_BUILD "Precompiled headers (library, Python extension), unity batches (library, CLI, tests)" ON)

function(stabilis_precompile target)
  cmake_parse_arguments(PCH "" "" "HEADERS" ${ARGN})
  if(STABILIS_FAST_BUILD)
    target_compile_options(${target} PRIVATE -Winvalid-pch)
    target_precompile_headers(${target} PRIVATE ${PCH_HEADERS})
  endif()
endfunction()

function(stabilis_unity target)
  if(STABILIS_FAST_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON)
  endif()
endfunction()
