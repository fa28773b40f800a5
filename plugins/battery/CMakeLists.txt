hevsim_add_plugin(hevsim_battery SOURCES battery.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # Why: -fno-math-errno lets std::sqrt vectorise in the optimisers' prepared step (nothing here
  # reads errno); -ffp-contract=off keeps the AVX2/AVX-512 clones bit-identical to the plain build.
  set_source_files_properties(battery.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off")
endif()
