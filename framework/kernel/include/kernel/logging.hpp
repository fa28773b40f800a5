#pragma once
#include <hevsim/logger.hpp>
#include <string>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim {
/// A logger for code outside a run (tests, tools) and the kernel's contexts: named `name`, with
/// the kernel's sinks (spdlog).
Logger& named_logger(const std::string& name);
}  // namespace hevsim

namespace hevsim::kernel {
/// -1 quiet (errors only), 0 warnings (default), 1 info (-v), 2 debug (-vv).
void set_log_level(int verbosity);
}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
