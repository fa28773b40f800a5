# Stochastic dynamic programming (docs/sdp.md): `hevsim sdp train` on the kernel's run API. The
# policy file's reader and writer are strategy.sdp's own (plugins/sdp/, SDK only), compiled here
# too; the threads are strategy.dp's (plugins/dp/dp_threads.hpp, header only).
find_package(Threads REQUIRED)
set(_policy ${CMAKE_SOURCE_DIR}/plugins/sdp)
add_library(hevsim_sdp STATIC src/sdp_file.cpp src/sdp_costs.cpp src/chain.cpp src/model.cpp src/solver.cpp
  src/decisions.cpp src/train.cpp src/sdp_policy.cpp
  ${_policy}/policy_file.cpp ${_policy}/policy_read.cpp ${_policy}/policy_check.cpp)
target_include_directories(hevsim_sdp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/plugins)
target_link_libraries(hevsim_sdp PUBLIC hevsim_kernel PRIVATE Threads::Threads)
