# The verifier soak test (tools/soak/run.sh). Not part of the default build: configure with
# -DSTABILIS_BUILD_SOAK=ON (cmake/StabilisSanitizers.cmake adds this folder then).
add_executable(soak_verify soak_verify.cpp)
target_link_libraries(soak_verify PRIVATE stabilis_core)
stabilis_warnings(soak_verify)
