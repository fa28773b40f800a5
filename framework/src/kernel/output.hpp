#pragma once
// Kernel-private: an output folder that appears whole or not at all.
#include <string>

namespace hevsim::kernel {

/// Files go into a hidden temporary sibling of `final_dir`; commit() renames it into place.
/// Destroyed without commit(), it removes the temporary folder.
class AtomicDir {
public:
  /// Refuses an existing non-empty `final_dir` unless `force` (ConfigError-like: throws
  /// std::invalid_argument with the reason).
  AtomicDir(const std::string& final_dir, bool force);
  ~AtomicDir();
  AtomicDir(const AtomicDir&) = delete;
  AtomicDir& operator=(const AtomicDir&) = delete;
  /// Writes `name` inside the temporary folder (itself via a temporary file + rename).
  void write(const std::string& name, const std::string& content);
  const std::string& temp_path() const { return tmp_; }
  void commit();

private:
  std::string final_, tmp_;
  bool force_ = false, committed_ = false;
};

/// Writes one file atomically (temporary name in the same folder, then rename).
void write_file_atomic(const std::string& path, const std::string& content);

/// Checks (without creating anything) that `final_dir` may be used as an output folder.
/// Returns an error message or "".
std::string check_output_dir(const std::string& final_dir, bool force);

}  // namespace hevsim::kernel
