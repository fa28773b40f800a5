hevsim_add_plugin(hevsim_powertrain SOURCES series.cpp bev.cpp parallel.cpp conventional.cpp power_split.cpp
  power_split_controls.cpp)
