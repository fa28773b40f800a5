add_subdirectory(cycles)
add_subdirectory(road_load)
