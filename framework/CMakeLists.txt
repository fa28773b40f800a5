# Two libraries (docs/architecture.md):
#  - hevsim_sdk: what plugins link and see (include/hevsim/: values, parameters, diagnostics, JSON,
#    tables, roles, the registration macro); exported as hevsim::sdk;
#  - hevsim_kernel: the kernel (YAML reader, registry, scenario, runner, schema, outputs, matrix),
#    linked by the CLI, the tests and the Python module; never by plugins, not exported.
add_library(hevsim_sdk SHARED
  src/diagnostics.cpp src/value.cpp src/params.cpp src/json.cpp src/roles.cpp src/table.cpp src/files.cpp src/text.cpp)
add_library(hevsim::sdk ALIAS hevsim_sdk)
target_include_directories(hevsim_sdk
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Why PUBLIC: kernel and plugins must agree on Boost.DLL's filesystem choice (the manifest of every
# plugin uses Boost.DLL's alias macro).
target_compile_definitions(hevsim_sdk PUBLIC BOOST_DLL_USE_STD_FS)
target_link_libraries(hevsim_sdk PUBLIC Boost::headers)
set_target_properties(hevsim_sdk PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME sdk)
install(TARGETS hevsim_sdk EXPORT hevsimTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hevsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")

add_library(hevsim_kernel SHARED
  src/logging.cpp src/yaml_io.cpp src/paths.cpp src/registry.cpp src/scenario.cpp src/schema.cpp
  src/plant.cpp src/trace.cpp src/ledger.cpp src/runner.cpp src/recording.cpp src/output.cpp src/run_checks.cpp src/plausibility.cpp src/session.cpp
  src/matrix.cpp src/matrix_cases.cpp src/matrix_run.cpp src/matrix_case_files.cpp src/matrix_results.cpp src/matrix_compare.cpp)
target_include_directories(hevsim_kernel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hevsim_kernel PUBLIC hevsim_sdk PRIVATE yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
set_target_properties(hevsim_kernel PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
# Installed for the CLI (and the Python module), but not part of the exported SDK.
install(TARGETS hevsim_kernel LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# Kernel-private headers for the CLI, the tests and the benchmarks (never for plugins).
add_library(hevsim_kernel_headers INTERFACE)
target_include_directories(hevsim_kernel_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
