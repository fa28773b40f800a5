add_library(hevsim_framework SHARED
  src/diagnostics.cpp src/value.cpp src/params.cpp src/json.cpp src/roles.cpp src/table.cpp
  src/files.cpp src/text.cpp src/logging.cpp src/yaml_io.cpp src/paths.cpp src/registry.cpp src/scenario.cpp src/schema.cpp
  src/runner.cpp src/output.cpp src/matrix.cpp src/matrix_cases.cpp src/matrix_run.cpp src/matrix_case_files.cpp src/matrix_results.cpp src/matrix_compare.cpp
  src/plant_check_api.cpp src/run_checks.cpp src/plausibility.cpp)
add_library(hevsim::framework ALIAS hevsim_framework)
target_include_directories(hevsim_framework
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Why PUBLIC: kernel and plugins must agree on Boost.DLL's filesystem choice.
target_compile_definitions(hevsim_framework PUBLIC BOOST_DLL_USE_STD_FS)
target_link_libraries(hevsim_framework PUBLIC Boost::headers PRIVATE yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
set_target_properties(hevsim_framework PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
  EXPORT_NAME framework)
# Exported as hevsim::framework (hevsimTargets.cmake, see the top-level CMakeLists.txt). Only the
# public include/hevsim/ is installed; src/kernel/ stays private to the CLI and the tests.
install(TARGETS hevsim_framework EXPORT hevsimTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hevsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")

# Kernel-private headers for the CLI and the tests (never for plugins).
add_library(hevsim_kernel_headers INTERFACE)
target_include_directories(hevsim_kernel_headers INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
