# hevsim_add_plugin(NAME SOURCES...
#                   [OUTPUT_DIRECTORY dir] [NO_MANIFEST] [ABI n] [NO_INSTALL])
# The only way a hevsim plugin library is built: hidden visibility, --no-undefined, the exported
# manifest (one per library), the plugin folder, and an $ORIGIN-relative RPATH to the framework.
set(_HEVSIM_PLUGIN_CMAKE_DIR ${CMAKE_CURRENT_LIST_DIR})

function(hevsim_add_plugin name)
  cmake_parse_arguments(P "NO_MANIFEST;NO_INSTALL" "OUTPUT_DIRECTORY;ABI" "SOURCES" ${ARGN})
  set(srcs ${P_SOURCES} ${P_UNPARSED_ARGUMENTS})
  if(NOT P_NO_MANIFEST)
    if(P_ABI)
      set(HEVSIM_MANIFEST_ABI ${P_ABI})
    else()
      set(HEVSIM_MANIFEST_ABI "::hevsim::kAbiVersion")
    endif()
    set(HEVSIM_MANIFEST_NAME ${name})
    set(gen ${CMAKE_CURRENT_BINARY_DIR}/${name}_manifest.cpp)
    configure_file(${_HEVSIM_PLUGIN_CMAKE_DIR}/plugin_manifest.cpp.in ${gen} @ONLY)
    list(APPEND srcs ${gen})
  endif()
  add_library(${name} MODULE ${srcs})
  set_property(GLOBAL APPEND PROPERTY HEVSIM_PLUGIN_TARGETS ${name})
  if(TARGET hevsim::framework)
    target_link_libraries(${name} PRIVATE hevsim::framework)
  else()
    target_link_libraries(${name} PRIVATE hevsim_framework)
  endif()
  set_target_properties(${name} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    INSTALL_RPATH "$ORIGIN/../.."
    BUILD_WITH_INSTALL_RPATH ON)
  target_link_options(${name} PRIVATE "LINKER:--no-undefined")
  if(P_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${P_OUTPUT_DIRECTORY}
      BUILD_WITH_INSTALL_RPATH OFF BUILD_RPATH "${CMAKE_BINARY_DIR}/lib")
  elseif(DEFINED HEVSIM_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HEVSIM_PLUGIN_OUTPUT_DIR})
  endif()
  if(NOT P_NO_INSTALL AND NOT P_OUTPUT_DIRECTORY AND DEFINED HEVSIM_PLUGIN_INSTALL_DIR)
    install(TARGETS ${name} LIBRARY DESTINATION ${HEVSIM_PLUGIN_INSTALL_DIR})
  endif()
endfunction()
