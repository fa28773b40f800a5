find_package(CLI11 CONFIG REQUIRED)
# The command lines live here (hevsim and its subcommands); framework/ holds the libraries they call.
add_executable(hevsim hevsim/main.cpp hevsim/cli.cpp hevsim/matrix_cli.cpp hevsim/calibrate_cmd.cpp hevsim/study_cli.cpp
  hevsim/sdp_cli.cpp)
target_link_libraries(hevsim PRIVATE hevsim_kernel hevsim_matrix hevsim_calibrate hevsim_study hevsim_sdp CLI11::CLI11)
target_compile_definitions(hevsim PRIVATE HEVSIM_VERSION="${PROJECT_VERSION}")
set_target_properties(hevsim PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}" BUILD_WITH_INSTALL_RPATH ON)
install(TARGETS hevsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# hevsim-plot (Python 3 + matplotlib): beside the CLI, where `hevsim run --plot` looks for it.
set(_plot_out ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/hevsim-plot)
set(_plot_mod ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/hevsim_plot_engine.py)  # its engine and fuel plots, imported
add_custom_command(OUTPUT ${_plot_out} ${_plot_mod}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hevsim-plot ${_plot_out}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hevsim_plot_engine.py ${_plot_mod}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hevsim-plot ${CMAKE_CURRENT_SOURCE_DIR}/hevsim_plot_engine.py
  COMMENT "Copying hevsim-plot to bin/")
add_custom_target(hevsim_plot ALL DEPENDS ${_plot_out} ${_plot_mod})
install(PROGRAMS hevsim-plot DESTINATION ${CMAKE_INSTALL_BINDIR})

# hevsim-study-plot (Python 3 + matplotlib): gap.json and tune.json plots, beside the CLI.
set(_study_plot_out ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/hevsim-study-plot)
add_custom_command(OUTPUT ${_study_plot_out}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/hevsim-study-plot ${_study_plot_out}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hevsim-study-plot COMMENT "Copying hevsim-study-plot to bin/")
add_custom_target(hevsim_study_plot ALL DEPENDS ${_study_plot_out})
install(PROGRAMS hevsim-study-plot DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES hevsim_plot_engine.py DESTINATION ${CMAKE_INSTALL_BINDIR})
