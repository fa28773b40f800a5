#pragma once
// Kernel-private: an output folder that appears whole or not at all, and is marked as hevsim's.
#include <string>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// Written into every output folder (run, matrix, matrix case, merge). `--force` and
/// `matrix run --resume` touch only folders that hold it: hevsim never replaces or deletes a
/// folder it did not create.
constexpr const char* kOutputMarker = ".hevsim-output";

/// Files go into a hidden temporary sibling of `final_dir` (`.NAME.tmp-PID-N`, which gets the
/// marker first); commit() renames it into place. Destroyed without commit(), it removes the
/// temporary folder. Temporaries of dead processes beside `final_dir` are removed first.
class AtomicDir {
 public:
  /// Refuses an existing non-empty `final_dir` unless `force` and it is a hevsim output (throws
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

/// Checks (without creating anything) that `final_dir` may be used as an output folder: absent,
/// empty, or (with `force`) a previous hevsim output. Returns an error message or "".
std::string check_output_dir(const std::string& final_dir, bool force);

/// True when `dir` holds the output marker (a regular file, not a link).
bool is_hevsim_output(const std::string& dir);

/// The marker's content: what wrote the folder, on which host, as which process.
std::string output_marker_text(const std::string& what);

/// Removes temporaries (`.NAME.tmp-PID-N`, `.NAME.old-PID-N`, folders; `NAME.tmp-PID-N` files)
/// in `dir` left by processes of this host that are no longer running. With `name` non-empty,
/// only those of that output name. Never touches a live process's temporaries or anything else.
void remove_stale_temporaries(const std::string& dir, const std::string& name = "");

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
