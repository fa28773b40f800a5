#pragma once
// Kernel-private: where the executable, its plugins and its data are.
#include <string>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {
/// Folder of the running executable.
std::string executable_dir();
/// Makes `prefix` the root of the folders below in place of <exe>/.. (for a host that is not the
/// hevsim executable: the Python module passes the prefix it was built or installed in). Call it
/// before anything reads them; "" restores the default.
void set_prefix(const std::string& prefix);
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
HEVSIM_KERNEL_API_END
