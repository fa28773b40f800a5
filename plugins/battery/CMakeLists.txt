hevsim_add_plugin(hevsim_battery SOURCES battery.cpp)
