# `hevsim calibrate` as a library (the CLI, the tests and the Python module call it): road-load and
# efficiency-scale fits, and fuel fits to fuel-flow logs. Why PRIVATE Eigen and NLopt: only calibrate_fit.cpp and
# fuel_fit.cpp include them, no header does.
find_package(NLopt CONFIG REQUIRED)  # NLopt::nlopt (Debian libnlopt-cxx-dev): the fuel fit's bounded optimiser
add_library(hevsim_calibrate STATIC src/calibrate.cpp src/calibrate_fit.cpp src/calibrate_run.cpp src/calibrate_report.cpp
            src/fuel_set.cpp src/fuel_fit.cpp src/fuel_calibrate.cpp src/fuel_report.cpp)
target_include_directories(hevsim_calibrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hevsim_calibrate PUBLIC hevsim_kernel PRIVATE Eigen3::Eigen NLopt::nlopt)
