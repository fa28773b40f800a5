hevsim_add_plugin(hevsim_ecms SOURCES ecms.cpp)
