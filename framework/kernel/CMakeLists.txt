# libhevsim_kernel.so: the kernel (include/kernel/ holds its headers, for the CLI, the batch
# libraries, the tests, the benchmarks and the Python module; never for plugins).
add_library(hevsim_kernel SHARED
  src/logging.cpp src/yaml_io.cpp src/paths.cpp src/registry.cpp src/scenario.cpp src/schema.cpp
  src/plant.cpp src/trace.cpp src/ledger.cpp src/runner.cpp src/recording.cpp src/output.cpp src/run_checks.cpp
  src/plausibility.cpp src/summary.cpp src/run_folder.cpp src/session.cpp src/digest.cpp src/tree_limits.cpp
  src/procedure.cpp)
target_include_directories(hevsim_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hevsim_kernel PUBLIC hevsim_sdk PRIVATE yaml-cpp spdlog::spdlog ${CMAKE_DL_LIBS})
# Why hidden: the headers' HEVSIM_KERNEL_API_BEGIN/END blocks are the interface (kernel/export.hpp).
set_target_properties(hevsim_kernel PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Installed for the CLI (and the Python module), but not part of the exported SDK.
install(TARGETS hevsim_kernel LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
