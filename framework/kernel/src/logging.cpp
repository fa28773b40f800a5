// The only translation unit that includes spdlog (its templates are expensive to compile).
#include "kernel/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <hevsim/logger.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace hevsim {
namespace {

spdlog::level::level_enum to_spd(LogLevel l) {
  switch (l) {
    case LogLevel::trace:
      return spdlog::level::trace;
    case LogLevel::debug:
      return spdlog::level::debug;
    case LogLevel::info:
      return spdlog::level::info;
    case LogLevel::warn:
      return spdlog::level::warn;
    case LogLevel::error:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}

struct State {
  std::mutex mu;
  spdlog::sink_ptr sink;
  spdlog::level::level_enum level = spdlog::level::warn;
  std::map<std::string, std::unique_ptr<Logger>> loggers;
  std::vector<std::shared_ptr<spdlog::logger>> raw;
};

State& state() {
  static State* s = new State;  // Why: leaked on purpose; loggers may be used during exit.
  return *s;
}

class SpdLogger final : public Logger {
 public:
  explicit SpdLogger(std::shared_ptr<spdlog::logger> l) : l_(std::move(l)) {}
  void log(LogLevel level, const std::string& message) override { l_->log(to_spd(level), message); }
  bool enabled(LogLevel level) const override { return l_->should_log(to_spd(level)); }

 private:
  std::shared_ptr<spdlog::logger> l_;
};

}  // namespace

Logger& named_logger(const std::string& name) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mu);
  auto it = s.loggers.find(name);
  if (it != s.loggers.end()) return *it->second;
  if (!s.sink) s.sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto l = std::make_shared<spdlog::logger>(name, s.sink);
  l->set_level(s.level);
  l->set_pattern("[%n] %l: %v");
  s.raw.push_back(l);
  auto& slot = s.loggers[name];
  slot = std::make_unique<SpdLogger>(l);
  return *slot;
}

namespace kernel {
void set_log_level(int verbosity) {
  State& s = state();
  std::lock_guard<std::mutex> lock(s.mu);
  s.level = verbosity < 0    ? spdlog::level::err
            : verbosity == 0 ? spdlog::level::warn
            : verbosity == 1 ? spdlog::level::info
                             : spdlog::level::debug;
  for (auto& l : s.raw) l->set_level(s.level);
}
}  // namespace kernel
}  // namespace hevsim
