hevsim_add_plugin(hevsim_cycles SOURCES cycles.cpp)
