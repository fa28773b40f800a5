hevsim_add_plugin(hevsim_powertrain SOURCES series.cpp bev.cpp parallel.cpp conventional.cpp)
