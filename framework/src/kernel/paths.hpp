#pragma once
// Kernel-private: where the executable, its plugins and its data are.
#include <string>

namespace hevsim::kernel {
/// Folder of the running executable.
std::string executable_dir();
/// <exe>/../lib/hevsim/plugins
std::string builtin_plugin_dir();
/// <exe>/../share/hevsim/data
std::string data_dir();
/// <exe>/../share/hevsim
std::string share_dir();
/// Absolute, lexically normal form of `p` relative to folder `base` (when p is relative).
std::string resolve_path(const std::string& p, const std::string& base);
std::string parent_dir(const std::string& file);
std::string absolute(const std::string& p);
}  // namespace hevsim::kernel
