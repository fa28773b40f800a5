hevsim_add_plugin(hevsim_obd SOURCES obd.cpp)
