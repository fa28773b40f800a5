hevsim_add_plugin(hevsim_rule_based SOURCES rule_based.cpp parallel_rules.cpp power_follower.cpp multipoint.cpp
  power_split_rules.cpp)
