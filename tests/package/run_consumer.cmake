# ctest package.consumer: install this build into a scratch prefix, configure and build
# tests/package/consumer against it with find_package(Stabilis), and run both programs.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P run_consumer.cmake
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/consumer -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer_runtime)
run(${WORK_DIR}/build/consumer_core ${SOURCE_DIR}/problems/fuel_cell.yaml)
if(NOT last_output MATCHES "^fuel_cell 3 3")
  message(FATAL_ERROR "consumer_core printed '${last_output}'")
endif()
run(${WORK_DIR}/prefix/bin/stabilis check ${SOURCE_DIR}/problems/fuel_cell.yaml)
message(STATUS "installed package works: runtime, core and the CLI")
