#pragma once
// Kernel-private: the one writer of a run's folder (hevsim run, Python's out=, each matrix case):
// its time series streamed while the run goes, the resolved scenario, the summary and whatever the
// caller adds (a matrix case's case.json), appearing at once at commit() or not at all.
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "kernel/export.hpp"
#include "kernel/output.hpp"
#include "kernel/recording.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

class RunFolder {
 public:
  /// Size and FNV-1a 64 hash of a file of the folder.
  struct FileFacts {
    std::uint64_t bytes = 0, fnv1a64 = 0;
  };

  /// A folder that appears at `dir` on commit(): its hidden temporary sibling is made now (an
  /// existing `dir` is refused unless `force` and it is a hevsim output; std::invalid_argument).
  RunFolder(const std::string& dir, bool force);
  /// A folder kept in memory until place(): for a run made before its place may be written.
  RunFolder();
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  /// Also keep each file's size and hash (files()); set before the first write.
  void hash_files(bool on) { hash_ = on; }
  /// The folder's timeseries.csv, streamed (rows: every `step`-th, see OutputParams::step()); with
  /// `background`, formatted on a thread of its own. Once per folder.
  CsvWriter& timeseries(std::size_t step, bool background);
  /// A further time series of its own name (a procedure's runs: "timeseries_01_cd_1.csv"); once per name.
  CsvWriter& timeseries_file(const std::string& name, std::size_t step, bool background);
  void write(const std::string& name, const std::string& content);
  /// Every file written so far, the time series once its writer is closed (with hash_files(true)).
  const std::map<std::string, FileFacts>& files();
  /// A folder kept in memory: makes `dir` (as the first constructor) and writes what was kept.
  void place(const std::string& dir, bool force);
  /// Whether the folder has its place on disk (made at one, or place()d).
  bool placed() const { return dir_ != nullptr; }
  void commit();

 private:
  void put(const std::string& name, const std::string& content);
  std::unique_ptr<AtomicDir> dir_;
  std::map<std::string, std::string> kept_;  // in memory until place()
  std::string ts_text_;                      // the time series of a folder in memory
  std::unique_ptr<CsvWriter> ts_;
  struct Extra {
    std::string text;  // the series of a folder in memory
    std::unique_ptr<CsvWriter> writer;
  };
  std::map<std::string, Extra> extra_;
  std::map<std::string, FileFacts> facts_;
  bool hash_ = false;
};

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
