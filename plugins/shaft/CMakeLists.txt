hevsim_add_plugin(hevsim_shaft SOURCES shaft.cpp engine_curves.cpp)
