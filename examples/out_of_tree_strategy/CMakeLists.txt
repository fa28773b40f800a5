cmake_minimum_required(VERSION 3.20)
project(hevsim_thermostat_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hevsim 0.1 CONFIG REQUIRED)

hevsim_add_plugin(hevsim_thermostat SOURCES thermostat.cpp)
