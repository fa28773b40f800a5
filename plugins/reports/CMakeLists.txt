hevsim_add_plugin(hevsim_reports SOURCES sae_j1711.cpp)
