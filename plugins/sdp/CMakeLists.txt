hevsim_add_plugin(hevsim_sdp_strategy SOURCES sdp_strategy.cpp policy_file.cpp policy_read.cpp policy_check.cpp)
