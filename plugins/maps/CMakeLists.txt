hevsim_add_plugin(hevsim_maps SOURCES map_csv.cpp)
