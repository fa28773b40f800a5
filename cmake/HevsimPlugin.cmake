# hevsim_add_plugin(NAME SOURCES...
#                   [OUTPUT_DIRECTORY dir] [NO_MANIFEST] [ABI n] [NO_INSTALL])
# The only way a hevsim plugin library is built: hidden visibility, --no-undefined, the exported
# manifest (one per library), the plugin folder, and an RPATH to the framework.
# Two uses:
#  - in the hevsim tree (target hevsim_sdk exists): output in HEVSIM_PLUGIN_OUTPUT_DIR,
#    installed to HEVSIM_PLUGIN_INSTALL_DIR, RPATH $ORIGIN/../.. (lib/hevsim/plugins -> lib/);
#  - out of tree, after find_package(hevsim CONFIG) (installed as <prefix>/lib/cmake/hevsim/):
#    links hevsim::sdk and hevsim::components, builds into the current binary folder (or HEVSIM_PLUGIN_OUTPUT_DIR
#    / OUTPUT_DIRECTORY if given), RPATH to the installed framework's lib/ folder, installed to
#    lib/hevsim/plugins under CMAKE_INSTALL_PREFIX (or HEVSIM_PLUGIN_INSTALL_DIR if set).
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
  set_target_properties(${name} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${name} PRIVATE "LINKER:--no-undefined")

  if(TARGET hevsim_sdk)
    # In the hevsim tree.
    target_link_libraries(${name} PRIVATE hevsim_sdk hevsim_components)
    set_target_properties(${name} PROPERTIES INSTALL_RPATH "$ORIGIN/../.." BUILD_WITH_INSTALL_RPATH ON)
    set(fw_lib_dir ${CMAKE_BINARY_DIR}/lib)
    set(install_dir ${HEVSIM_PLUGIN_INSTALL_DIR})
  elseif(TARGET hevsim::sdk)
    # Out of tree, against an installed hevsim.
    target_compile_features(${name} PRIVATE cxx_std_17)
    target_link_libraries(${name} PRIVATE hevsim::sdk hevsim::components)
    if(DEFINED HEVSIM_LIBRARY_DIR)
      set(fw_lib_dir ${HEVSIM_LIBRARY_DIR})
    else()
      get_target_property(_loc hevsim::sdk LOCATION)
      get_filename_component(fw_lib_dir "${_loc}" DIRECTORY)
    endif()
    # Why both: $ORIGIN/../.. when installed beside the built-in plugins, the absolute folder
    # when installed (or run from the build folder) anywhere else.
    set_target_properties(${name} PROPERTIES BUILD_RPATH "${fw_lib_dir}" INSTALL_RPATH "$ORIGIN/../..;${fw_lib_dir}")
    if(DEFINED HEVSIM_PLUGIN_INSTALL_DIR)
      set(install_dir ${HEVSIM_PLUGIN_INSTALL_DIR})
    else()
      set(install_dir lib/hevsim/plugins)
    endif()
  else()
    message(FATAL_ERROR "hevsim_add_plugin(${name}): no hevsim SDK target; call find_package(hevsim CONFIG REQUIRED) first")
  endif()

  if(P_OUTPUT_DIRECTORY)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${P_OUTPUT_DIRECTORY}
      BUILD_WITH_INSTALL_RPATH OFF BUILD_RPATH "${fw_lib_dir}")
  elseif(DEFINED HEVSIM_PLUGIN_OUTPUT_DIR)
    set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HEVSIM_PLUGIN_OUTPUT_DIR})
  endif()
  if(NOT P_NO_INSTALL AND NOT P_OUTPUT_DIRECTORY AND install_dir)
    install(TARGETS ${name} LIBRARY DESTINATION ${install_dir})
  endif()
endfunction()
