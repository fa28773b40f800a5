# `hevsim calibrate` as a library (the CLI, the tests and the Python module call it): road-load and
# efficiency-scale fits. Why PRIVATE Eigen: only calibrate_fit.cpp includes it, no header does.
add_library(hevsim_calibrate STATIC src/calibrate.cpp src/calibrate_fit.cpp src/calibrate_run.cpp src/calibrate_report.cpp)
target_include_directories(hevsim_calibrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hevsim_calibrate PUBLIC hevsim_kernel PRIVATE Eigen3::Eigen)
