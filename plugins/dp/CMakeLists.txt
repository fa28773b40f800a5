hevsim_add_plugin(hevsim_dp SOURCES dp.cpp)
