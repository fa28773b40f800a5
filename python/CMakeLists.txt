# The Python package (docs/python.md): hevsim/ (pure Python) and hevsim._core (pybind11, one
# translation unit), built into build/python so `PYTHONPATH=build/python python3 -c "import hevsim"`
# works, and installed into <prefix>/${HEVSIM_PYTHON_INSTALL_DIR}/hevsim.
set(HEVSIM_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the hevsim package, relative to the prefix (Debian's layout for /usr)")
set(_pkg ${CMAKE_BINARY_DIR}/python/hevsim)

pybind11_add_module(hevsim_python MODULE NO_EXTRAS src/module.cpp)  # the other src/ files are its headers
target_link_libraries(hevsim_python PRIVATE hevsim_kernel hevsim_matrix hevsim_study hevsim_sdp)
# The package finds the prefix (plugins, data) relative to itself: build/python/hevsim -> build,
# <prefix>/${HEVSIM_PYTHON_INSTALL_DIR}/hevsim -> <prefix>.
file(RELATIVE_PATH _to_prefix /p/${HEVSIM_PYTHON_INSTALL_DIR}/hevsim /p)
string(REGEX REPLACE "/$" "" _to_prefix "${_to_prefix}")
set_target_properties(hevsim_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${_pkg}
  BUILD_RPATH "$ORIGIN/../../lib" INSTALL_RPATH "$ORIGIN/${_to_prefix}/${CMAKE_INSTALL_LIBDIR}")
# Plugins must be there for the module to be of use (tests import it right after the build).
get_property(_plugin_targets GLOBAL PROPERTY HEVSIM_PLUGIN_TARGETS)
add_dependencies(hevsim_python ${_plugin_targets})

file(GLOB _py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hevsim/*.py)
set(_copied)
foreach(f ${_py_sources})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${_pkg}/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${_pkg}/${n} DEPENDS ${f})
  list(APPEND _copied ${_pkg}/${n})
endforeach()
set(HEVSIM_PY_PREFIX "../..")
configure_file(config.py.in ${_pkg}/_config.py @ONLY)
set(HEVSIM_PY_PREFIX "${_to_prefix}")
configure_file(config.py.in ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py @ONLY)
add_custom_target(hevsim_python_files ALL DEPENDS ${_copied})
add_dependencies(hevsim_python hevsim_python_files)

install(TARGETS hevsim_python LIBRARY DESTINATION ${HEVSIM_PYTHON_INSTALL_DIR}/hevsim)
install(FILES ${_py_sources} ${CMAKE_CURRENT_BINARY_DIR}/install/_config.py DESTINATION ${HEVSIM_PYTHON_INSTALL_DIR}/hevsim)

if(HEVSIM_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE _py_test_ok OUTPUT_QUIET ERROR_QUIET)
  if(_py_test_ok EQUAL 0)
    add_test(NAME python.pytest COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python.pytest PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HEVSIM=${CMAKE_BINARY_DIR}/bin/hevsim;SRC=${CMAKE_SOURCE_DIR};BUILD=${CMAKE_BINARY_DIR}")
  else()
    message(WARNING "HEVSIM_PYTHON: ${Python3_EXECUTABLE} lacks pytest or numpy (Debian: python3-pytest python3-numpy); "
                    "the Python tests are not added")
  endif()
endif()
