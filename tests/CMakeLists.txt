find_package(Catch2 2 REQUIRED)
include(Catch)

# Why few binaries: each costs link time and a discovery run at build time (2 cores).
file(GLOB HEVSIM_UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
# The DP kernel is plugin-internal; the unit tests compile it too (dp_core.hpp's tests).
set(HEVSIM_DP_KERNEL_SOURCE ${CMAKE_SOURCE_DIR}/plugins/dp/dp_kernel.cpp)
# So is the SAE J1711 arithmetic of report.sae_j1711 (a separate CS test run is fed to it directly).
set(HEVSIM_J1711_CORE_SOURCE ${CMAKE_SOURCE_DIR}/plugins/reports/j1711_core.cpp ${CMAKE_SOURCE_DIR}/plugins/reports/j1711_runs.cpp)
add_executable(hevsim_unit_tests ${HEVSIM_UNIT_SOURCES} ${HEVSIM_DP_KERNEL_SOURCE} ${HEVSIM_J1711_CORE_SOURCE})
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${HEVSIM_DP_KERNEL_SOURCE} TARGET_DIRECTORY hevsim_unit_tests PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()
find_package(Threads REQUIRED)  # the DP solver's threads (plugins/dp/dp_threads.hpp)
target_link_libraries(hevsim_unit_tests PRIVATE hevsim_kernel hevsim_matrix hevsim_calibrate hevsim_study hevsim_sdp Catch2::Catch2WithMain Threads::Threads)
target_include_directories(hevsim_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/plugins)
target_compile_definitions(hevsim_unit_tests PRIVATE
  HEVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" HEVSIM_BINARY_DIR="${CMAKE_BINARY_DIR}")
catch_discover_tests(hevsim_unit_tests)

# Plugin tests load the built libraries through the real loader.
file(GLOB HEVSIM_PLUGIN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*.cpp)
add_executable(hevsim_plugin_tests ${HEVSIM_PLUGIN_TEST_SOURCES})
target_link_libraries(hevsim_plugin_tests PRIVATE hevsim_kernel hevsim_components Catch2::Catch2WithMain)
target_include_directories(hevsim_plugin_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/plugins)
target_compile_definitions(hevsim_plugin_tests PRIVATE
  HEVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}" HEVSIM_BINARY_DIR="${CMAKE_BINARY_DIR}"
  HEVSIM_PLUGIN_DIR="${HEVSIM_PLUGIN_OUTPUT_DIR}" HEVSIM_BAD_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/bad_plugins")
add_subdirectory(fixtures/bad_plugins)
get_property(_plugin_targets GLOBAL PROPERTY HEVSIM_PLUGIN_TARGETS)
add_dependencies(hevsim_plugin_tests hevsim ${_plugin_targets} hevsim_bad_plugins)
catch_discover_tests(hevsim_plugin_tests)

# CLI-level tests: exit codes, diagnostics, outputs.
file(GLOB HEVSIM_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.sh)
foreach(t ${HEVSIM_CLI_TESTS})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME cli.${n} COMMAND bash ${t})
  set_tests_properties(cli.${n} PROPERTIES ENVIRONMENT
    "HEVSIM=${CMAKE_BINARY_DIR}/bin/hevsim;SRC=${CMAKE_SOURCE_DIR};BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 600)
endforeach()
