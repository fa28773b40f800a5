hevsim_add_plugin(hevsim_shaft SOURCES shaft.cpp fuel_map_engine.cpp engine_curves.cpp)
