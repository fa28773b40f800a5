cmake_minimum_required(VERSION 3.20)
project(hevsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HEVSIM_BUILD_TESTS "Build the tests" ON)
option(HEVSIM_BUILD_BENCH "Build the benchmarks" ON)
option(HEVSIM_SANITIZE "Build with ASan + UBSan" OFF)
option(HEVSIM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; instruments the framework, not the plugins)" OFF)
if(HEVSIM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HEVSIM_FUZZ=ON needs clang (CXX=clang++); this is ${CMAKE_CXX_COMPILER_ID}")
endif()
if(HEVSIM_FUZZ AND HEVSIM_SANITIZE)
  message(FATAL_ERROR "HEVSIM_FUZZ brings its own sanitizers; leave HEVSIM_SANITIZE off")
endif()

# Why: plugins find the framework at $ORIGIN/../.., so the library folder must be plain lib/.
set(CMAKE_INSTALL_LIBDIR lib CACHE STRING "" FORCE)
include(GNUInstallDirs)
# The build tree mirrors the install layout: bin/, lib/, lib/hevsim/plugins/, share/hevsim/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(HEVSIM_PLUGIN_OUTPUT_DIR ${CMAKE_BINARY_DIR}/lib/hevsim/plugins)
set(HEVSIM_PLUGIN_INSTALL_DIR lib/hevsim/plugins)

if(HEVSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra)

find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)  # reading results files (framework/matrix/)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(HevsimPlugin)

add_subdirectory(framework)
add_subdirectory(plugins)
if(HEVSIM_FUZZ)
  # Why only the SDK, the kernel and the matrix library: they hold the readers under test. Plugins
  # are dlopened uninstrumented (clang puts the ASan runtime in the executable, which
  # --no-undefined plugins cannot see), and the CLI is not needed for fuzzing.
  foreach(lib hevsim_sdk hevsim_kernel hevsim_matrix)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  endforeach()
  enable_testing()
  add_subdirectory(tests/fuzz)
else()
  add_subdirectory(tools)
endif()

# Data, scenarios and schemas where the executable expects them (share/hevsim/...).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/hevsim)
foreach(d data scenarios schemas)
  if(NOT EXISTS ${CMAKE_BINARY_DIR}/share/hevsim/${d})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${d} ${CMAKE_BINARY_DIR}/share/hevsim/${d} SYMBOLIC)
  endif()
endforeach()
install(DIRECTORY data/ DESTINATION share/hevsim/data)
install(DIRECTORY scenarios/ DESTINATION share/hevsim/scenarios)
install(DIRECTORY schemas/ DESTINATION share/hevsim/schemas)

# The SDK: find_package(hevsim CONFIG) -> hevsim::sdk, hevsim::components + hevsim_add_plugin() (docs/writing-a-plugin docs).
include(CMakePackageConfigHelpers)
set(HEVSIM_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hevsim)
install(EXPORT hevsimTargets NAMESPACE hevsim:: DESTINATION ${HEVSIM_CMAKE_INSTALL_DIR})
configure_package_config_file(cmake/hevsimConfig.cmake.in ${CMAKE_BINARY_DIR}/cmake/hevsimConfig.cmake
  INSTALL_DESTINATION ${HEVSIM_CMAKE_INSTALL_DIR} PATH_VARS CMAKE_INSTALL_LIBDIR HEVSIM_PLUGIN_INSTALL_DIR)
# Why SameMinorVersion: before 1.0 a minor release may change the plugin ABI.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/hevsimConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/hevsimConfig.cmake ${CMAKE_BINARY_DIR}/cmake/hevsimConfigVersion.cmake
  cmake/HevsimPlugin.cmake cmake/plugin_manifest.cpp.in DESTINATION ${HEVSIM_CMAKE_INSTALL_DIR})

if(HEVSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEVSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The Python module (python/, docs/python.md): on by default when pybind11 and Python 3 with its
# headers are found.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Why: Debian's interpreter is the one python3-numpy and python3-pybind11 install into; a python3
  # earlier on PATH (pyenv) may lack them. -DPython3_EXECUTABLE=... picks another.
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
if(NOT HEVSIM_FUZZ)
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
endif()
# Why not under HEVSIM_SANITIZE: an ASan-instrumented extension cannot load into an uninstrumented
# interpreter unless the runtime is preloaded; turn it on explicitly to try that.
set(_hevsim_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT HEVSIM_SANITIZE)
  set(_hevsim_python_default ON)
endif()
option(HEVSIM_PYTHON "Build the Python module hevsim (pybind11)" ${_hevsim_python_default})
if(HEVSIM_PYTHON)
  if(NOT (Python3_FOUND AND pybind11_FOUND))
    message(FATAL_ERROR "HEVSIM_PYTHON=ON needs Python 3 with headers and pybind11 (Debian: python3-dev pybind11-dev python3-pybind11)")
  endif()
  message(STATUS "hevsim: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
  add_subdirectory(python)
else()
  if(HEVSIM_SANITIZE)
    message(STATUS "hevsim: Python module not built (off by default under HEVSIM_SANITIZE)")
  else()
    message(STATUS "hevsim: Python module not built (HEVSIM_PYTHON=OFF; needs pybind11-dev python3-pybind11 python3-dev)")
  endif()
endif()
