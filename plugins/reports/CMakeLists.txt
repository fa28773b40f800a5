# j1711_core.cpp and j1711_runs.cpp are also compiled into the unit tests (tests/CMakeLists.txt).
hevsim_add_plugin(hevsim_reports SOURCES sae_j1711.cpp j1711_core.cpp j1711_runs.cpp fuel_economy.cpp
  j1711_procedure.cpp epa_label.cpp label_core.cpp j1634_procedure.cpp)
