cmake_minimum_required(VERSION 3.20)
project(hevsim_fuel_cell_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# The installed SDK: hevsim::sdk (the plugin API), hevsim::components (the motor role this
# powertrain reuses) and hevsim_add_plugin().
find_package(hevsim 0.1 CONFIG REQUIRED)

hevsim_add_plugin(hevsim_fuel_cell SOURCES fuel_cell.cpp)
