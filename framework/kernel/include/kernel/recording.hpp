#pragma once
// Kernel-private: where a run's per-interval rows go while it runs. The loop hands every row to
// its sinks as it is made; nothing of the kind is kept unless a sink keeps it: a SeriesSink holds
// the whole time series in memory (Python, tests), a CsvWriter formats rows into timeseries.csv as
// the run goes (the CLI, matrices), so a long run's memory does not grow with its length.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <hevsim/roles.hpp>
#include <hevsim/text.hpp>
#include <memory>
#include <string>
#include <vector>

#include "kernel/export.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

class RowSink {
 public:
  virtual ~RowSink() = default;
  /// Before the first row: the column names and the trip's number of intervals.
  virtual void open(const std::vector<std::string>& names, std::size_t intervals) = 0;
  /// Interval k's values (k = 0, 1, ... in order), in the order of the names.
  virtual void row(std::size_t k, const double* values) = 0;
  /// After the last row of a run that completed (not called when it failed).
  virtual void close() {}
};

/// Keeps every row in a TimeSeries whose columns are sized to the whole trip at open() (so that
/// pointers into them stay valid while the run goes).
class SeriesSink final : public RowSink {
 public:
  explicit SeriesSink(TimeSeries& ts) : ts_(ts) {}
  void open(const std::vector<std::string>& names, std::size_t intervals) override;
  void row(std::size_t k, const double* values) override {
    for (std::size_t c = 0; c < cols_.size(); ++c) cols_[c][k] = values[c];
  }

 private:
  TimeSeries& ts_;
  std::vector<double*> cols_;
};

/// Formats rows as CSV (a header of the names, then one line per kept row; numbers in their
/// form of hevsim::put_number: shortest round trip, whole numbers as integers) through a 1 MiB buffer, into a new file
/// or a string. Keeps intervals 0, step, 2 step, ... and the last (step 1: all; step 0: none, the
/// header alone). With background(true) the formatting and writing run on a thread of their own,
/// fed chunks of rows (two chunks of at most 4096 rows in memory), so that a run and its output
/// share two cores.
class CsvWriter final : public RowSink {
 public:
  /// Into a file that must not exist yet (created exclusively, never through a link).
  static CsvWriter to_file(const std::string& path, std::size_t step);
  /// Into `out` (appended).
  static CsvWriter to_string(std::string& out, std::size_t step);
  CsvWriter(CsvWriter&& o) noexcept;
  CsvWriter& operator=(CsvWriter&&) = delete;
  ~CsvWriter() override;

  /// Also keep the FNV-1a 64 hash of every byte written (matrix case records).
  void hash_bytes(bool on) { hash_ = on; }
  /// Format and write on a thread of its own (set before open()).
  void background(bool on) { background_ = on; }

  void open(const std::vector<std::string>& names, std::size_t intervals) override;
  void row(std::size_t k, const double* values) override {
    if (step_ == 0 || (k % step_ != 0 && k + 1 != intervals_)) return;
    if (worker_) {
      queue_row(values);
      return;
    }
    format_row(values);
  }
  /// Writes out what is buffered and (a file) closes it; throws std::runtime_error on a write error.
  void close() override;

  std::uint64_t bytes() const { return bytes_ + static_cast<std::uint64_t>(at_ - buf_.get()); }
  std::uint64_t fnv1a64() const { return h_; }
  std::size_t rows() const { return rows_; }
  /// Whether the rows went through the thread (background(true) and a long enough output).
  bool threaded() const { return threaded_; }

  /// One number as it appears in the file (no terminator; at most kNumberChars characters).
  static constexpr std::size_t kNumberChars = hevsim::kNumberChars;
  static char* put(char* p, double v);

 private:
  struct Worker;
  CsvWriter(std::FILE* f, std::string path, std::string* out, std::size_t step);
  void format_row(const double* values) {
    if (static_cast<std::size_t>(end_ - at_) < row_bound_) flush();
    char* p = at_;
    for (std::size_t c = 0; c < ncols_; ++c) {
      // Why a cache of each column's last text: half the cells of a series repeat the cell above
      // (modes, set points, limits), and copying 32 bytes is much cheaper than formatting.
      Last& l = last_[c];
      std::uint64_t u;
      std::memcpy(&u, values + c, sizeof u);
      if (u == l.bits) {
        std::memcpy(p, l.text, kNumberChars);
        p += l.len;
      } else {
        char* q = put(p, values[c]);
        l.bits = u;
        l.len = static_cast<std::uint32_t>(q - p);
        std::memcpy(l.text, p, kNumberChars);
        p = q;
      }
      *p++ = ',';
    }
    p[-1] = '\n';
    at_ = p;
    ++rows_;
  }
  void queue_row(const double* values);
  void flush();

  std::FILE* f_ = nullptr;
  std::string path_;
  std::string* out_ = nullptr;
  std::size_t step_ = 1, intervals_ = 0, ncols_ = 0, row_bound_ = 0, rows_ = 0;
  std::unique_ptr<char[]> buf_;  // not zero-filled: only the pages written are touched
  std::size_t buf_size_ = 0;
  char* at_ = nullptr;
  char* end_ = nullptr;
  std::uint64_t bytes_ = 0, h_ = 14695981039346656037ull;
  bool hash_ = false, closed_ = false, background_ = false, threaded_ = false;
  std::unique_ptr<Worker> worker_;
  struct Last {
    std::uint64_t bits = 0x7ff8dead0000beefull;  // a NaN: rows hold finite values only
    std::uint32_t len = 0;
    char text[kNumberChars];
  };
  std::vector<Last> last_;
};

/// A whole time series through a writer (open, every row, close).
void write_series(const TimeSeries& ts, CsvWriter& w);
/// A whole time series as CSV text (header and every step-th row and the last).
std::string timeseries_csv(const TimeSeries& ts, std::size_t step = 1);

/// FNV-1a 64 over bytes, continuing from `h`.
std::uint64_t fnv1a64(const char* p, std::size_t n, std::uint64_t h = 14695981039346656037ull);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
