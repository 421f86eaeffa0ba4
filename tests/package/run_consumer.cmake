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
# Every installed header, each compiled on its own against the installed package (a header that
# needs a private dependency or an uninstalled header fails here), and none of them private.
file(GLOB_RECURSE installed_headers RELATIVE ${WORK_DIR}/prefix/include ${WORK_DIR}/prefix/include/stabilis/*.hpp)
list(LENGTH installed_headers header_count)
if(header_count LESS 50)
  message(FATAL_ERROR "only ${header_count} headers installed")
endif()
foreach(header IN LISTS installed_headers)
  if(header MATCHES "internal/")
    message(FATAL_ERROR "a private header is installed: ${header}")
  endif()
  string(MAKE_C_IDENTIFIER "${header}" id)
  file(WRITE ${WORK_DIR}/headers/${id}.cpp "#include \"${header}\"\n")
endforeach()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/consumer -B ${WORK_DIR}/build
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release -DHEADER_DIR=${WORK_DIR}/headers)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build --parallel 2)
run(${WORK_DIR}/build/consumer_runtime)
run(${WORK_DIR}/build/consumer_core ${SOURCE_DIR}/problems/fuel_cell.yaml)
if(NOT last_output MATCHES "^fuel_cell 3 3")
  message(FATAL_ERROR "consumer_core printed '${last_output}'")
endif()
run(${WORK_DIR}/prefix/bin/stabilis check ${SOURCE_DIR}/problems/fuel_cell.yaml)
# The Python package, when built: installed into the interpreter's site-packages under the prefix,
# importable from there alone (its RPATH finds the installed libstabilis, not the build tree's).
set(python_note "")
if(PYTHON)
  file(GLOB_RECURSE python_init ${WORK_DIR}/prefix/lib/__init__.py)
  list(FILTER python_init INCLUDE REGEX "/stabilis/__init__.py$")
  list(LENGTH python_init python_count)
  if(NOT python_count EQUAL 1)
    message(FATAL_ERROR "expected one installed Python package, found '${python_init}'")
  endif()
  get_filename_component(site_dir ${python_init} DIRECTORY)
  get_filename_component(site_dir ${site_dir} DIRECTORY)
  # The module and the libstabilis it loads must both be the installed ones (its RPATH), not the
  # build tree's.
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site_dir} ${PYTHON} -c
                          "import stabilis, sys; p = stabilis.Problem.load(sys.argv[1]); lib = [l.split()[-1] for l in open('/proc/self/maps') if 'libstabilis.so' in l][0]; print(p.name, len(p.states), stabilis._stabilis.__file__, lib)"
                          ${SOURCE_DIR}/problems/fuel_cell.yaml
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^fuel_cell 3 ${site_dir}/stabilis/_stabilis[^ ]* ${WORK_DIR}/prefix/")
    message(FATAL_ERROR "installed Python package failed (${rc}): ${out}\n${err}")
  endif()
  set(python_note ", the Python package in ${site_dir}")
endif()
message(STATUS "installed package works: runtime, core, the CLI${python_note} and ${header_count} headers on their own")
