hevsim_add_plugin(hevsim_battery SOURCES battery.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # Why: -fno-math-errno lets std::sqrt vectorise in the optimisers' prepared step (nothing here
  # reads errno); -ffp-contract=off keeps the AVX2/AVX-512 clones bit-identical to the plain build;
  # -fno-trapping-math lets predict_many()'s table look-up vectorise (GCC 12 keeps a branch around
  # the double-to-int conversion otherwise). None of them changes the result of an operation.
  set_source_files_properties(battery.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-ffp-contract=off;-fno-trapping-math")
endif()
