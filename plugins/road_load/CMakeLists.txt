hevsim_add_plugin(hevsim_road_load SOURCES road_load.cpp)
