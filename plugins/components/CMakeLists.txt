# The component roles (motor, gen-set, machine, engine): header-only contracts between plugin
# libraries, installed with the SDK for out-of-tree powertrains. The kernel never includes them.
add_library(hevsim_components INTERFACE)
add_library(hevsim::components ALIAS hevsim_components)
target_include_directories(hevsim_components INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hevsim_components INTERFACE hevsim_sdk)
set_target_properties(hevsim_components PROPERTIES EXPORT_NAME components)
install(TARGETS hevsim_components EXPORT hevsimTargets)
install(DIRECTORY include/hevsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
