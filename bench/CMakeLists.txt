add_executable(bench_loop bench_loop.cpp)
target_link_libraries(bench_loop PRIVATE hevsim_kernel)
target_compile_definitions(bench_loop PRIVATE HEVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# dp_kernel.cpp: the plugin's own kernel choice (kernel::relax_best), so the bench names the kernel
# strategy.dp runs.
add_executable(bench_dp bench_dp.cpp ${CMAKE_SOURCE_DIR}/plugins/dp/dp_kernel.cpp)
target_link_libraries(bench_dp PRIVATE hevsim_kernel)
target_include_directories(bench_dp PRIVATE ${CMAKE_SOURCE_DIR}/plugins)
target_compile_definitions(bench_dp PRIVATE HEVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
