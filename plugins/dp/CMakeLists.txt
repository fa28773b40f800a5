hevsim_add_plugin(hevsim_dp SOURCES dp.cpp dp_kernel.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # Why: the kernel's scalar and vector variants must give the same bits (no fused multiply-add).
  set_source_files_properties(dp_kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
endif()
# The backward pass runs on a team of std::threads (dp_threads.hpp).
find_package(Threads REQUIRED)
target_link_libraries(hevsim_dp PRIVATE Threads::Threads)
