#pragma once
/// Source locations, configuration diagnostics and the kernel's error types.
#include <hevsim/export.hpp>
#include <hevsim/text.hpp>  // format_number, excerpt: what messages are made of
#include <stdexcept>
#include <string>
#include <vector>

HEVSIM_SDK_API_BEGIN
namespace hevsim {

/// A place in a configuration source: file, 1-based line and column (0 = unknown).
struct Mark {
  std::string file;
  int line = 0;
  int col = 0;
  /// "file:line:col", or just the file when line is unknown.
  std::string str() const;
};

/// One configuration problem, printed as `file:line:col: error: key.path: message`.
struct Diagnostic {
  Mark mark;
  std::string path;     ///< dotted key path, e.g. "battery.capacity_kwh"
  std::string message;  ///< what is wrong, ending with "(got X)" where a value was given
  std::string str() const;
};

/// Thrown for configuration errors (exit code 2); carries every problem found.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Diagnostic> diags);
  ConfigError(Mark mark, std::string path, std::string message);
  ~ConfigError() override;
  const std::vector<Diagnostic>& diagnostics() const { return diags_; }

 private:
  std::vector<Diagnostic> diags_;
};

// Why the out-of-line destructors: they are the key functions that put these classes' vtables
// and type information in the framework library. An exception thrown by a plugin must not depend
// on code of a library that may be unloaded while the exception propagates.

/// Thrown when a plugin library cannot be loaded or used (exit code 3).
class PluginError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~PluginError() override;
};

/// Thrown for a problem with what a command was given outside a scenario's keys (exit code 2): an
/// output folder, a results or log file, an option, an environment variable. The message names
/// the thing (the file or folder, the option) and what is wrong with it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~InputError() override;
};

/// Thrown when a run fails after configuration succeeded (exit code 1).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
  ~RuntimeError() override;
};

/// Collects diagnostics so that all problems are reported before anything runs.
class Diagnostics {
 public:
  void error(const Mark& mark, const std::string& path, const std::string& message);
  void add(const Diagnostic& d) { list_.push_back(d); }
  void merge(const ConfigError& e);
  bool empty() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  const std::vector<Diagnostic>& list() const { return list_; }
  /// Throws ConfigError with everything collected, if anything was.
  void throw_if_any() const;

 private:
  std::vector<Diagnostic> list_;
};

/// Closest candidate by edit distance, or "" when none is reasonably close.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace hevsim
HEVSIM_SDK_API_END
