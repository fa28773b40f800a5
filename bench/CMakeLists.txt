add_executable(bench_loop bench_loop.cpp)
target_link_libraries(bench_loop PRIVATE hevsim_framework hevsim_kernel_headers)
target_compile_definitions(bench_loop PRIVATE HEVSIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
