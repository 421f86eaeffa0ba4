# The verifier soak tests (tools/soak/run.sh). Not part of the default build: configure with
# -DSTABILIS_BUILD_SOAK=ON (cmake/StabilisSanitizers.cmake adds this folder then).
#   soak_verify     the linear certificate verifier on random closed loops (soak_verify.cpp)
#   soak_nonlinear  the whole-design verifier on random nonlinear plants, nominal and robust
#                   (parameter ranges), (soak_nonlinear.cpp)
add_executable(soak_verify soak_verify.cpp)
target_link_libraries(soak_verify PRIVATE stabilis_core)
stabilis_warnings(soak_verify)

add_executable(soak_nonlinear soak_nonlinear.cpp nonlinear/random_plant.cpp nonlinear/exact_plant.cpp
                              nonlinear/witnesses.cpp nonlinear/tampering.cpp
                              nonlinear/box_loops.cpp nonlinear/robust_tampering.cpp)
target_include_directories(soak_nonlinear PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(soak_nonlinear PRIVATE stabilis_core)
stabilis_warnings(soak_nonlinear)
