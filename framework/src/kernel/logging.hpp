#pragma once
namespace hevsim::kernel {
/// -1 quiet (errors only), 0 warnings (default), 1 info (-v), 2 debug (-vv).
void set_log_level(int verbosity);
}  // namespace hevsim::kernel
