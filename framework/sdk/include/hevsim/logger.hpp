#pragma once
/// The logging facade the kernel hands to each plugin (backed by a named spdlog logger).
#include <hevsim/export.hpp>
#include <string>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

enum class LogLevel { trace, debug, info, warn, error };

class Logger {
 public:
  virtual ~Logger();
  virtual void log(LogLevel level, const std::string& message) = 0;
  virtual bool enabled(LogLevel level) const = 0;
  void debug(const std::string& m) {
    if (enabled(LogLevel::debug)) log(LogLevel::debug, m);
  }
  void info(const std::string& m) { log(LogLevel::info, m); }
  void warn(const std::string& m) { log(LogLevel::warn, m); }
  void error(const std::string& m) { log(LogLevel::error, m); }
};

}  // namespace hevsim
HEVSIM_SDK_API_END
