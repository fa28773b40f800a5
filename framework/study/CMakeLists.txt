# Studies on the kernel's run API (docs/tuning.md): gap attribution between two runs of one trip
# and the tuning of strategy parameters against the DP's optimum.
find_package(NLopt CONFIG REQUIRED)  # Debian libnlopt-cxx-dev: NLopt::nlopt (derivative-free optimisers)
add_library(hevsim_study STATIC src/gap.cpp src/tune_file.cpp src/tune_eval.cpp src/tune.cpp src/tune_schema.cpp)
target_include_directories(hevsim_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hevsim_study PUBLIC hevsim_kernel hevsim_matrix PRIVATE NLopt::nlopt)
