# libhevsim_sdk.so: what every plugin links (include/hevsim/).
add_library(hevsim_sdk SHARED
  src/diagnostics.cpp src/value.cpp src/params.cpp src/json.cpp src/roles.cpp src/table.cpp src/files.cpp src/text.cpp)
add_library(hevsim::sdk ALIAS hevsim_sdk)
target_include_directories(hevsim_sdk
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Why PUBLIC: kernel and plugins must agree on Boost.DLL's filesystem choice (the manifest of every
# plugin uses Boost.DLL's alias macro).
target_compile_definitions(hevsim_sdk PUBLIC BOOST_DLL_USE_STD_FS)
target_link_libraries(hevsim_sdk PUBLIC Boost::headers)
# Why hidden: the headers' HEVSIM_SDK_API_BEGIN/END blocks are the interface (hevsim/export.hpp).
set_target_properties(hevsim_sdk PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME sdk
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
install(TARGETS hevsim_sdk EXPORT hevsimTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/hevsim DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
