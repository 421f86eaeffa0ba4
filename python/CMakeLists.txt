# The Python package `stabilis`: a CPython extension (pybind11) over the pipeline layer
# (lib/stabilis/pipeline) and the matrix-level numerics, plus the pure-Python front in
# python/stabilis/. In the build tree the package is build/python/stabilis (PYTHONPATH=build/python);
# `cmake --install` puts it into the interpreter's site-packages under the prefix.
#
# The interpreter: Debian's python3-numpy and python3-pybind11 belong to /usr/bin/python3, which
# need not be the first python3 on PATH (a pyenv or virtualenv one often is), so it is the default;
# -DPython3_EXECUTABLE=... picks another one that has numpy.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter the Python package is built for")
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(package_dir ${PROJECT_BINARY_DIR}/python/stabilis)
pybind11_add_module(stabilis_python MODULE NO_EXTRAS
  src/module.cpp src/convert.cpp src/bind_matrix.cpp src/bind_problem.cpp src/bind_design.cpp
  src/bind_simulate.cpp src/bind_homotopy.cpp)
set_target_properties(stabilis_python PROPERTIES OUTPUT_NAME _stabilis LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(stabilis_python PRIVATE stabilis_core fmt::fmt)
target_include_directories(stabilis_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(stabilis_python PRIVATE STABILIS_PYTHON_VERSION="${PROJECT_VERSION}")
stabilis_warnings(stabilis_python)
stabilis_precompile(stabilis_python HEADERS <pybind11/pybind11.h> <pybind11/stl.h> <pybind11/numpy.h>
  <pybind11/functional.h> <pybind11/complex.h> <nlohmann/json.hpp> <ginac/ginac.h>
  [["stabilis/linalg/dense.hpp"]] <string> <vector>)

# The pure-Python part, copied beside the extension at build time (edits reach build/python on
# the next build).
file(GLOB python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stabilis/*.py)
set(copied)
foreach(source IN LISTS python_sources)
  get_filename_component(name ${source} NAME)
  add_custom_command(OUTPUT ${package_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${package_dir}/${name}
                     DEPENDS ${source})
  list(APPEND copied ${package_dir}/${name})
endforeach()
add_custom_target(stabilis_python_sources ALL DEPENDS ${copied})
add_dependencies(stabilis_python stabilis_python_sources)

# site-packages under the prefix, as the interpreter names it (Debian: lib/python3.11/dist-packages,
# which /usr/local's python3 searches; elsewhere lib/python3.X/site-packages).
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import os, sys, sysconfig; print(os.path.join('lib', 'python%d.%d' % sys.version_info[:2], os.path.basename(sysconfig.get_path('platlib'))))"
  OUTPUT_VARIABLE default_python_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
set(STABILIS_PYTHON_INSTALL_DIR ${default_python_dir} CACHE PATH
    "Where `cmake --install` puts the package, relative to the prefix")
include(GNUInstallDirs)
file(RELATIVE_PATH module_to_lib /${STABILIS_PYTHON_INSTALL_DIR}/stabilis /${CMAKE_INSTALL_LIBDIR})
set_target_properties(stabilis_python PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_lib}")
install(TARGETS stabilis_python LIBRARY DESTINATION ${STABILIS_PYTHON_INSTALL_DIR}/stabilis)
install(FILES ${python_sources} DESTINATION ${STABILIS_PYTHON_INSTALL_DIR}/stabilis)
