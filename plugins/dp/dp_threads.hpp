#pragma once
// The DP's threads: how many, a team that runs one body per thread, and a barrier whose last
// arriving thread runs the serial step between two stages. Plugin-internal, header-only (the unit
// tests compile it too). No dependency beyond the standard library.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace hevsim_dp {
namespace threads {

constexpr std::size_t kMaxThreads = 1024;

/// The number of threads a solve uses: `requested` when > 0, else HEVSIM_THREADS when set (a
/// whole number 1 .. 1024; anything else throws std::invalid_argument naming the value), else
/// std::thread::hardware_concurrency() (1 when unknown).
inline std::size_t resolve(std::size_t requested) {
  if (requested > 0) return requested < kMaxThreads ? requested : kMaxThreads;
  if (const char* env = std::getenv("HEVSIM_THREADS")) {
    const std::string v(env);
    std::size_t value = 0;
    bool ok = !v.empty() && v.size() <= 4;
    for (char c : v) {
      ok = ok && c >= '0' && c <= '9';
      value = value * 10 + static_cast<std::size_t>(c - '0');
    }
    if (!ok || value < 1 || value > kMaxThreads)
      throw std::invalid_argument("HEVSIM_THREADS must be a whole number 1 .. 1024 (got '" + v + "')");
    return value;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : hw;
}

/// The solves running at once in this process (Python threads, an embedding host). A solve that
/// shares the cores takes at most cores / solves threads, so that two solves on two cores do not
/// run four threads that wait for each other at every stage's barrier. The solution does not depend
/// on the count.
class Share {
 public:
  Share() { active().fetch_add(1, std::memory_order_acq_rel); }
  ~Share() { active().fetch_sub(1, std::memory_order_acq_rel); }
  Share(const Share&) = delete;
  Share& operator=(const Share&) = delete;
  /// Threads this solve may take (at least 1).
  std::size_t cap() const {
    const unsigned hw = std::thread::hardware_concurrency();
    const std::size_t n = active().load(std::memory_order_acquire);
    const std::size_t c = (hw == 0 ? 1 : hw) / (n == 0 ? 1 : n);
    return c == 0 ? 1 : c;
  }

 private:
  static std::atomic<std::size_t>& active() {
    static std::atomic<std::size_t> a{0};
    return a;
  }
};

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

/// A reusable barrier for a fixed team. arrive_and_wait(last) returns once every member has
/// arrived; the last to arrive runs `last()` first, so the others see its writes. Waiting spins
/// briefly (a DP stage lasts tens of microseconds, a sleep and wake-up about as long), then blocks
/// on a condition variable (so a descheduled partner on a busy machine costs no spinning core).
class Barrier {
 public:
  explicit Barrier(std::size_t n) : n_(n) {}
  template <class F>
  void arrive_and_wait(F&& last) {
    const std::uint64_t gen = gen_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      last();
      arrived_.store(0, std::memory_order_relaxed);
      {
        std::lock_guard<std::mutex> lock(m_);
        gen_.store(gen + 1, std::memory_order_release);
      }
      cv_.notify_all();
      return;
    }
    for (int i = 0; i < kSpin; ++i) {
      if (gen_.load(std::memory_order_acquire) != gen) return;
      cpu_relax();
    }
    std::unique_lock<std::mutex> lock(m_);
    cv_.wait(lock, [&] { return gen_.load(std::memory_order_acquire) != gen; });
  }

 private:
  static constexpr int kSpin = 2500;  // pause instructions: about 50 us here (20 ns each on this Zen 5)
  const std::size_t n_;
  std::atomic<std::size_t> arrived_{0};
  std::atomic<std::uint64_t> gen_{0};
  std::mutex m_;
  std::condition_variable cv_;
};

/// Runs body(w) for w = 0 .. n-1, w = 0 on the calling thread and the others on threads started
/// here, and joins them. The bodies start together once every thread exists; if one cannot be
/// started (a resource limit), none runs and the std::system_error is rethrown here. The body must
/// not throw (the solver catches inside it, so that every member keeps arriving at the barrier);
/// if one does anyway the process terminates, as for any exception escaping a thread.
template <class F>
void run_team(std::size_t n, F&& body) {
  std::atomic<int> gate{0};  // 0: wait, 1: run, 2: abandon
  std::vector<std::thread> team;
  team.reserve(n > 0 ? n - 1 : 0);
  auto member = [&body, &gate](std::size_t w) {
    while (gate.load(std::memory_order_acquire) == 0) std::this_thread::yield();
    if (gate.load(std::memory_order_acquire) == 1) body(w);
  };
  try {
    for (std::size_t w = 1; w < n; ++w) team.emplace_back(member, w);
  } catch (...) {
    gate.store(2, std::memory_order_release);
    for (std::thread& t : team) t.join();
    throw;
  }
  gate.store(1, std::memory_order_release);
  body(0);
  for (std::thread& t : team) t.join();
}

/// The first failure of a stage, by work-item index, so the exception a solve throws does not
/// depend on which thread met it first.
class FirstError {
 public:
  void record(std::size_t item, std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(m_);
    if (!error_ || item < item_) {
      item_ = item;
      error_ = e;
    }
    failed_.store(true, std::memory_order_release);
  }
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  void rethrow_if_any() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex m_;
  std::size_t item_ = 0;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
};

}  // namespace threads
}  // namespace hevsim_dp
