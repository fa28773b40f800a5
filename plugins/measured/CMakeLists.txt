hevsim_add_plugin(hevsim_measured SOURCES measured.cpp)
