#include "kernel/recording.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace hevsim::kernel {

std::uint64_t fnv1a64(const char* p, std::size_t n, std::uint64_t h) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

void SeriesSink::open(const std::vector<std::string>& names, std::size_t intervals) {
  cols_.clear();
  for (const auto& nm : names) {
    const std::size_t c = ts_.add_column(nm);
    ts_.data(c).resize(intervals);
  }
  for (std::size_t c = 0; c < names.size(); ++c) cols_.push_back(ts_.data(c).data());
}

namespace {
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;
}  // namespace

char* CsvWriter::put(char* p, double v) { return put_number(p, v); }

CsvWriter::CsvWriter(std::FILE* f, std::string path, std::string* out, std::size_t step)
    : f_(f), path_(std::move(path)), out_(out), step_(step) {}

/// The background thread and the two chunks of rows it alternates with the run.
struct CsvWriter::Worker {
  static constexpr std::size_t kChunkRows = 4096;
  std::mutex mu;
  std::condition_variable cv;
  std::unique_ptr<double[]> chunk[2];  // the run fills one while the thread formats the other
  std::size_t rows[2] = {0, 0};
  bool full[2] = {false, false};
  std::size_t filling = 0;  // the chunk the run fills
  bool done = false;        // no more chunks (close, or a failed run)
  std::exception_ptr error;
  std::thread thread;
};

CsvWriter::CsvWriter(CsvWriter&& o) noexcept
    : f_(o.f_),
      path_(std::move(o.path_)),
      out_(o.out_),
      step_(o.step_),
      intervals_(o.intervals_),
      ncols_(o.ncols_),
      row_bound_(o.row_bound_),
      rows_(o.rows_),
      buf_(std::move(o.buf_)),
      buf_size_(o.buf_size_),
      at_(o.at_),
      end_(o.end_),
      bytes_(o.bytes_),
      h_(o.h_),
      hash_(o.hash_),
      closed_(o.closed_),
      background_(o.background_),
      threaded_(o.threaded_),
      worker_(std::move(o.worker_)),
      last_(std::move(o.last_)) {
  o.f_ = nullptr;
  o.out_ = nullptr;
  o.at_ = o.end_ = nullptr;
  o.closed_ = true;
}

CsvWriter CsvWriter::to_file(const std::string& path, std::size_t step) {
  std::FILE* f = std::fopen(path.c_str(), "wbx");  // x: never through an existing file or link
  if (!f) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  std::setvbuf(f, nullptr, _IONBF, 0);  // Why: the writer buffers itself; a second copy costs
  return CsvWriter(f, path, nullptr, step);
}

CsvWriter CsvWriter::to_string(std::string& out, std::size_t step) { return CsvWriter(nullptr, "", &out, step); }

CsvWriter::~CsvWriter() {
  if (worker_) {  // a run that failed: the thread stops without writing what is queued
    {
      std::lock_guard<std::mutex> g(worker_->mu);
      worker_->done = true;
      worker_->full[0] = worker_->full[1] = false;
    }
    worker_->cv.notify_all();
    if (worker_->thread.joinable()) worker_->thread.join();
  }
  if (f_) std::fclose(f_);  // the folder it is in is removed unseen
}

void CsvWriter::queue_row(const double* values) {
  Worker& w = *worker_;
  std::size_t& n = w.rows[w.filling];
  std::memcpy(w.chunk[w.filling].get() + n * ncols_, values, ncols_ * sizeof(double));
  if (++n < Worker::kChunkRows) return;
  std::unique_lock<std::mutex> g(w.mu);
  w.full[w.filling] = true;
  w.cv.notify_all();
  const std::size_t next = 1 - w.filling;
  w.cv.wait(g, [&] { return !w.full[next] || w.error; });
  if (w.error) std::rethrow_exception(w.error);
  w.filling = next;
  w.rows[next] = 0;
}

void CsvWriter::open(const std::vector<std::string>& names, std::size_t intervals) {
  intervals_ = intervals;
  ncols_ = names.size();
  row_bound_ = ncols_ * (kNumberChars + 1) + 1;
  last_.assign(ncols_, Last{});
  std::size_t header = 1;
  for (const auto& n : names) header += n.size() + 1;
  // Why no more than the output needs: a short run's writer should cost what its file costs.
  const std::size_t kept = step_ == 0 ? 0 : intervals / step_ + 2;
  const double need = static_cast<double>(header) + static_cast<double>(kept) * static_cast<double>(row_bound_);
  const auto fit = static_cast<std::size_t>(std::min(static_cast<double>(kBufferBytes), need));
  buf_size_ = std::max({fit, 2 * row_bound_, header});
  buf_.reset(new char[buf_size_]);
  at_ = buf_.get();
  end_ = buf_.get() + buf_size_;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (c) *at_++ = ',';
    std::memcpy(at_, names[c].data(), names[c].size());
    at_ += names[c].size();
  }
  *at_++ = '\n';
  // Why only for long outputs: a thread and two chunks cost more than a short series takes to write.
  if (background_ && kept > 4 * Worker::kChunkRows) {
    threaded_ = true;
    worker_ = std::make_unique<Worker>();
    Worker& w = *worker_;
    for (auto& c : w.chunk) c.reset(new double[Worker::kChunkRows * ncols_]);
    // The thread formats the chunks in order (0, 1, 0, ...) and writes; an error stops it and is
    // rethrown to the run at its next hand-over or at close().
    w.thread = std::thread([this, &w] {
      std::size_t next = 0;
      for (;;) {
        {
          std::unique_lock<std::mutex> g(w.mu);
          w.cv.wait(g, [&] { return w.full[next] || w.done; });
          if (!w.full[next]) return;
        }
        try {
          const double* v = w.chunk[next].get();
          for (std::size_t r = 0; r < w.rows[next]; ++r) format_row(v + r * ncols_);
        } catch (...) {
          std::lock_guard<std::mutex> g(w.mu);
          w.error = std::current_exception();
          w.cv.notify_all();
          return;
        }
        {
          std::lock_guard<std::mutex> g(w.mu);
          w.full[next] = false;
        }
        w.cv.notify_all();
        next = 1 - next;
      }
    });
  }
}

void CsvWriter::flush() {
  const std::size_t n = static_cast<std::size_t>(at_ - buf_.get());
  if (n == 0) return;
  if (hash_) h_ = kernel::fnv1a64(buf_.get(), n, h_);
  if (out_) {
    out_->append(buf_.get(), n);
  } else if (f_) {
    if (std::fwrite(buf_.get(), 1, n, f_) != n)
      throw std::runtime_error("cannot write '" + path_ + "': " + std::strerror(errno));
  }
  bytes_ += n;
  at_ = buf_.get();
}

void CsvWriter::close() {
  if (closed_) return;
  closed_ = true;
  if (worker_) {
    Worker& w = *worker_;
    {
      std::lock_guard<std::mutex> g(w.mu);
      if (w.rows[w.filling] > 0) w.full[w.filling] = true;
      w.cv.notify_all();
    }
    {
      // The thread takes the last chunk, then finds done with nothing full and ends.
      std::unique_lock<std::mutex> g(w.mu);
      w.cv.wait(g, [&] { return (!w.full[0] && !w.full[1]) || w.error; });
      w.done = true;
    }
    w.cv.notify_all();
    w.thread.join();
    const std::exception_ptr e = w.error;
    worker_.reset();
    if (e) std::rethrow_exception(e);
  }
  flush();
  if (f_) {
    static const bool want_sync = [] {
      const char* e = std::getenv("HEVSIM_FSYNC");
      return e && std::string(e) == "1";
    }();
    const bool flushed = std::fflush(f_) == 0 && (!want_sync || ::fsync(fileno(f_)) == 0);
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    if (!flushed || !closed) throw std::runtime_error("cannot write '" + path_ + "': " + std::strerror(errno));
  }
}

void write_series(const TimeSeries& ts, CsvWriter& w) {
  const std::size_t rows = ts.rows(), nc = ts.names().size();
  w.open(ts.names(), rows);
  std::vector<double> row(nc);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < nc; ++c) row[c] = ts.data(c)[r];
    w.row(r, row.data());
  }
  w.close();
}

std::string timeseries_csv(const TimeSeries& ts, std::size_t step) {
  std::string out;
  CsvWriter w = CsvWriter::to_string(out, step);
  write_series(ts, w);
  return out;
}

}  // namespace hevsim::kernel
