hevsim_add_plugin(hevsim_motor_map SOURCES motor_map.cpp)
