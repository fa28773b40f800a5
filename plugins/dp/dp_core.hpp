#pragma once
// Deterministic backward dynamic programming over a uniform 1-D state grid (paper eq. 9-13):
//   J_N(x) = 0 where the terminal constraint holds (else infeasible),
//   J_k(x) = min_u { c_k(u) + J_k+1(f_k(x, u)) },  J_k+1 interpolated linearly between grid points.
// Infeasible is +inf and is counted and reported, never replaced by a large penalty.
// Plugin-internal (also compiled into the tests, which compare it with exhaustive enumeration).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dp_kernel.hpp"
#include "dp_policy.hpp"
#include "dp_threads.hpp"
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hevsim_dp {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// An allocator for large tables written before they are read: no value-initialisation (resize()
/// leaves the values to the writer), and blocks of 4 MB or more on 2 MB boundaries with
/// transparent huge pages asked for. Why: the kept cost-to-go of the paper DP at 0.001 % is 11 MB
/// per solve; filling it first and its 4 kB first-touch page faults were 15 % of the solve.
template <class T>
struct BigTableAllocator {
  using value_type = T;
  BigTableAllocator() = default;
  template <class U>
  BigTableAllocator(const BigTableAllocator<U>&) noexcept {}
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < 2 * kHuge) return static_cast<T*>(::operator new(bytes));
    void* p = ::operator new (bytes, std::align_val_t{kHuge});
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, bytes / kHuge * kHuge, MADV_HUGEPAGE);  // a hint: without huge pages nothing changes
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < 2 * kHuge)
      ::operator delete(p);
    else
      ::operator delete (p, std::align_val_t{kHuge});
  }
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;  // default-initialised: left as it is
  }
  template <class U, class... A>
  void construct(U* p, A&&... a) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
  }
  template <class U>
  bool operator==(const BigTableAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const BigTableAllocator<U>&) const noexcept {
    return false;
  }
};

struct Grid {
  double x0 = 0, dx = 1;
  std::size_t n = 2;
  double at(std::size_t i) const { return x0 + dx * static_cast<double>(i); }
  double last() const { return at(n - 1); }
};

/// Linear interpolation of J on the grid at x; +inf outside the grid or next to an infeasible node
/// (unless x sits on a feasible node to round-off).
inline double interp(const Grid& g, const double* J, double x) {
  const double s = (x - g.x0) / g.dx;
  if (!(s >= -1e-9) || !(s <= static_cast<double>(g.n - 1) + 1e-9)) return kInf;
  double fl = std::floor(s);
  if (fl < 0) fl = 0;
  std::size_t i = static_cast<std::size_t>(fl);
  if (i >= g.n - 1) i = g.n - 2;
  const double w = s - static_cast<double>(i);
  if (w <= 1e-9) return J[i];
  if (w >= 1 - 1e-9) return J[i + 1];
  return (1 - w) * J[i] + w * J[i + 1];
}

struct Solution {
  Grid grid;
  std::size_t stages = 0, controls = 0, modes = 1;
  Policy policy;           ///< rows m * stages + k, states 0 .. n-1; Policy::kNone = infeasible
  std::vector<double> J0;  ///< cost-to-go at stage 0, modes x n
  /// With Problem::keep_cost_to_go: the cost-to-go of stage k (0 .. stages) and mode m at
  /// J_all[(k * modes + m) * n], its boundary point and value at Jb_all[k * modes + m].
  std::vector<double, BigTableAllocator<double>> J_all;  ///< every row written by the solver (keep())
  std::vector<double> b_all, Jb_all;
  std::vector<std::size_t> infeasible_states;  ///< per stage, summed over modes
  std::size_t evaluations = 0;
  const char* kernel = "scalar";    ///< the relaxation kernel variant that ran (dp_kernel.hpp)
  std::size_t threads = 1;          ///< threads the backward pass ran on
  std::vector<double> boundary;     ///< (stages + 1) x modes: lowest feasible state per stage (+inf: none)
  std::vector<double> J0_boundary;  ///< boundary at stage 0 per mode
  std::vector<double> J0b;          ///< cost-to-go on the stage-0 boundary per mode
  Policy::Index u(std::size_t k, std::size_t i, std::size_t m = 0) const { return policy.at(m * stages + k, i); }
  const double* J0_of(std::size_t m) const { return &J0[m * grid.n]; }
};

/// A DP over (mode m, grid state x): the mode is a small discrete memory such as "the gen-set ran
/// in the last stage". `next(k, m, u, out)` fills out[i] = f_k(m, x_i, u) for every grid point
/// (NaN = infeasible transition), or `next_range` the same for a tile of them (preferred: the
/// solver then runs every control over one cache-sized tile of states at a time); `cost(k, m, u)`
/// is the stage cost (+inf = control not allowed); `next_mode(k, m, u)` the mode after stage k; `terminal_low` the
/// lowest terminal state (states below it are infeasible; -inf for none).
///
/// Why a boundary line: with plain interpolation a state whose successor falls between an
/// infeasible and a feasible node counts as infeasible, so the feasible set erodes by up to a grid
/// cell per stage and the optimum is biased (badly, with many stages). When `next_one(k, m, u, x)`
/// (the single-state transition, increasing in x) is given, the lowest feasible state b_k(m) is
/// found exactly by a root search (lowest_reaching) each stage (boundary-line method, Sundstrom
/// et al. 2010) and the cost-to-go between b_k(m) and the first node above it is interpolated from
/// the boundary's own cost-to-go.
///
/// Threads: each stage's states are split over `threads` threads (0 = HEVSIM_THREADS when set, else
/// every core; threads::resolve). The solution does not depend on the count, bit for bit: each
/// state's cost-to-go and control are computed by the same operations whichever thread computes
/// them, the boundary root search of a (stage, mode) is one work item, and counts are summed as
/// integers. So next, next_range, next_one, cost and next_mode are called CONCURRENTLY from
/// several threads (different states, modes or controls of one stage): they must only read what
/// they share (the battery's const predict()/prepared table and the planned load do), and write
/// only the output they are given.
struct Problem {
  Grid grid;
  std::size_t stages = 0, modes = 1, controls = 1;
  std::function<void(std::size_t, std::size_t, std::size_t, double*)> next;
  /// Optional, preferred: out[j] = f_k(m, x_(first+j), u) for j < count (the states in tiles).
  std::function<void(std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, double*)> next_range;
  /// Optional, in place of next_range: also returns whether the transition has a cost that
  /// depends on the state (e.g. a price on power the battery cannot give) for any of the tile's
  /// states, and then fills extra[j] >= 0 with it for every j (0 for most); the tile then runs the
  /// scalar kernel. When it returns false, extra[] is not read (it need not be written).
  std::function<bool(std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, double*, double*)>
      next_range_extra;
  /// Keep every stage's cost-to-go (Solution::J_all), for a forward pass that looks one stage ahead.
  bool keep_cost_to_go = false;
  std::size_t tile = 512;                                                         ///< states per tile with next_range
  std::function<double(std::size_t, std::size_t, std::size_t, double)> next_one;  // optional
  std::function<double(std::size_t, std::size_t, std::size_t)> cost;
  std::function<std::size_t(std::size_t, std::size_t, std::size_t)> next_mode;
  /// Optional: transition(k, m, u) == transition(k, m2, u2) promises that (m, u) and (m2, u2) have
  /// the same successors and extra costs at every state of stage k (e.g. modes that differ only in
  /// their costs or next modes). The solver then computes such a transition once per tile of
  /// states and relaxes every (mode, control) that uses it (the results are unchanged, bit for bit).
  std::function<std::size_t(std::size_t, std::size_t, std::size_t)> transition;
  /// Optional: admissible_below(k, m, u) = i promises that control u is not admissible in mode m
  /// of stage k at grid states i and above (e.g. eq. 14's "no generation at the top of the
  /// window"): they are not relaxed with it, as if their successors were NaN. Why not NaN from
  /// next_range: transitions that differ only in this range are then shared (transition).
  std::function<std::size_t(std::size_t, std::size_t, std::size_t)> admissible_below;
  double terminal_low = -kInf;
  double terminal_high = kInf;
  std::size_t threads = 0;  ///< threads for the backward pass; 0 = auto (see above)
  /// Take at most cores / (solves running at once in the process) of them (threads::Share); off
  /// when the count was asked for explicitly.
  bool share_cores = false;
};

namespace detail {
/// Cost-to-go at x given nodes J and the boundary (b, Jb): +inf below b or off the grid.
inline double cost_to_go(const Grid& g, const double* J, double b, double Jb, double x) {
  const double sidx = (x - g.x0) / g.dx;
  if (!(sidx >= -1e-9 && sidx <= static_cast<double>(g.n - 1) + 1e-9)) return kInf;
  if (x < b - 1e-12 * std::max(1.0, std::fabs(b))) return kInf;
  std::size_t idx = sidx <= 0 ? 0 : static_cast<std::size_t>(sidx);
  if (idx >= g.n - 1) idx = g.n - 2;
  const double w = sidx - static_cast<double>(idx);
  const double xl = g.at(idx);
  if (xl < b && std::isfinite(Jb) && b < g.at(idx + 1)) {
    // Between the boundary point and the next node.
    if (!(J[idx + 1] < kInf)) return x <= b + 1e-12 ? Jb : kInf;
    const double wb = (x - b) / (g.at(idx + 1) - b);
    return (1 - wb) * Jb + wb * J[idx + 1];
  }
  if (w <= 1e-9) return J[idx];
  if (w >= 1 - 1e-9) return J[idx + 1];
  return (1 - w) * J[idx] + w * J[idx + 1];
}
}  // namespace detail

/// The lowest x in [lo, hi] with f(x) >= target, for f nondecreasing with f(lo) < target <= f(hi),
/// to about 1e-13 relative: the returned x always satisfies f(x) >= target. Why not plain
/// bisection: f is nearly linear (a SOC step), so false position (Illinois variant) needs a handful
/// of evaluations where bisection needs 50; after 12 steps bisection takes over (flat or kinked f
/// converge slowly otherwise).
template <class F>
double lowest_reaching(F&& f, double lo, double hi, double flo, double fhi, double target) {
  double a = lo, b = hi, fa = flo - target, fb = fhi - target;  // fa < 0 <= fb
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    if (b - a <= 0x1p-44 * std::max(1.0, std::fabs(b))) break;
    double x = it < 12 && fb - fa > 0 ? b - fb * ((b - a) / (fb - fa)) : 0.5 * (a + b);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    if (!(x > a && x < b)) break;  // no double between a and b
    const double fx = f(x) - target;
    if (fx >= 0) {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;
      side = 1;
    } else {
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    }
  }
  return b;
}

namespace detail {

/// The backward pass of solve_problem(). Each stage is split into work items: the boundary root
/// search of every mode, and chunks of states (every mode of a chunk in one item, so that a
/// transition shared by modes is computed once per chunk; without next_range: whole modes, one per
/// item); each thread of the team runs its own items (make_plan), and the last thread to finish a
/// stage joins the pieces in state order (policy runs, infeasible counts) and sets up the next
/// stage while the others wait at the barrier.
class Solver {
 public:
  Solver(const Problem& P, Solution& s)
      : P_(P), g_(P.grid), s_(s), n_(P.grid.n), M_(P.modes), exact_(static_cast<bool>(P.next_one)) {
    relax_ = kernel::relax_best(&s_.kernel);
    // Without next_range the successors come for the whole grid at once: one chunk per mode.
    tile_ = P.next_range || P.next_range_extra ? std::max<std::size_t>(8, P.tile) : n_;
    // At least 64 states per thread and range; without next_range, at least a mode per thread.
    const std::size_t most = ranged() ? std::max<std::size_t>(1, n_ / 64) : M_;
    std::size_t want = std::min(threads::resolve(P.threads), most);
    if (P.share_cores) want = std::min(want, share_.cap());
    team_ = std::max<std::size_t>(1, want);
    make_plan();
    workers_.resize(team_);
    next_.reset(new Counter[team_]);
    for (Worker& w : workers_) {
      w.xn.resize(tile_);
      w.best.resize(tile_);
      w.extra.resize(tile_);
      w.deferred.resize(tile_);
    }
    Jn_.resize(M_ * n_);
    Jk_.resize(M_ * n_);
    bn_.resize(M_);
    Jbn_.resize(M_);
    bk_.resize(M_);
    Jbk_.resize(M_);
    allowed_.resize(M_);
    s_.threads = team_;
  }

  void run() {
    terminal();
    if (P_.keep_cost_to_go) {
      s_.J_all.clear();
      s_.J_all.resize((P_.stages + 1) * M_ * n_);  // not filled: keep() writes every stage's rows
      s_.b_all.assign((P_.stages + 1) * M_, kInf);
      s_.Jb_all.assign((P_.stages + 1) * M_, kInf);
      keep(P_.stages);
    }
    if (P_.stages == 0) return;
    k_ = P_.stages - 1;
    begin_stage();
    threads::Barrier barrier(team_);
    barrier_ = &barrier;
    threads::run_team(team_, [this](std::size_t w) { work(w); });
    error_.rethrow_if_any();
  }

  std::vector<double> Jn_, bn_, Jbn_;  ///< after run(): stage 0

 private:
  bool ranged() const { return static_cast<bool>(P_.next_range) || static_cast<bool>(P_.next_range_extra); }
  /// With keep_cost_to_go: the cost-to-go now in Jn_ (and its boundary) as stage k's.
  void keep(std::size_t k) {
    if (!P_.keep_cost_to_go) return;
    std::copy(Jn_.begin(), Jn_.end(), s_.J_all.begin() + static_cast<long>(k * M_ * n_));
    for (std::size_t m = 0; m < M_; ++m) {
      s_.b_all[k * M_ + m] = bn_[m];
      s_.Jb_all[k * M_ + m] = Jbn_[m];
    }
  }
  struct Allowed {  // per allowed control of a (stage, mode): the kernel's arguments and the next mode
    kernel::Relax r;
    std::size_t u, mn;
    std::size_t slot;   // its shared transition's place in Worker::shared, or kOwn: computed for itself
    std::size_t below;  // states from here on may not use it (Problem::admissible_below)
  };
  static constexpr std::size_t kOwn = static_cast<std::size_t>(-1);
  // Why a cap: a tile's shared successors and extra costs stay in the first- and second-level
  // caches (32 transitions x 512 states x 16 bytes = 256 kB); beyond it a transition is recomputed.
  static constexpr std::size_t kMaxShared = 32;
  struct Chunk {
    std::size_t first, count;
  };
  struct Item {  // one thread's share of a stage: a root search (mode m) or chunk c of mode m (m == M_: of every mode)
    bool root;
    std::size_t m, c;
  };
  struct Piece {  // the outputs of one (mode, chunk) of a stage
    std::vector<Policy::Run> runs;
    std::size_t infeasible = 0, evaluations = 0;
  };
  struct Worker {  // one thread's buffers, a chunk long, and its timing (rebalance())
    std::vector<double> xn, best, extra;
    std::vector<std::uint32_t> deferred;
    std::vector<double> shared_x, shared_extra;  // per slot of a shared transition (begin_stage): a chunk each
    std::vector<char> shared_done, shared_any;   // per slot: computed for this item's chunk; its extra flag
    double relax_s = 0, root_s = 0, per_state_s = 0, fixed_s = 0;
    std::size_t states = 0;  // (mode, state) pairs relaxed in the last stage, its partners' included
  };

  // Static work split. Why not a shared queue of chunks: a chunk's successors read the cost-to-go
  // near its own states, which the same thread wrote one stage earlier when it owns the same
  // states every stage; handed out dynamically, half of those reads came from the other core's
  // cache (measured: the kernel took 1.7 times the CPU time on 2 threads). So thread t owns the
  // states cut_[t] .. cut_[t+1] - 1 of every mode, in chunks of at most tile_, an item a chunk of
  // every mode (without next_range: whole modes, mode m on thread m % T), and the root search of
  // mode m runs on thread T - 1 - m % T. rebalance() moves the cuts between stages; a thread that
  // runs out of its own items takes its partners' (work()).
  void make_plan() {
    const std::size_t T = team_;
    plan_.resize(T);
    for (std::vector<Item>& p : plan_) p.clear();  // keeps their memory: this runs between most stages
    chunks_.clear();
    if (exact_)
      for (std::size_t m = 0; m < M_; ++m) plan_[T - 1 - m % T].push_back({true, m, 0});
    if (!ranged()) {
      chunks_.push_back({0, n_});
      for (std::size_t m = 0; m < M_; ++m) plan_[m % T].push_back({false, m, 0});
    } else {
      if (cut_.empty())  // equal ranges to begin with, on multiples of 8 states (whole vectors, whole cache lines of J)
        for (std::size_t t = 0; t <= T; ++t) cut_.push_back(t == T ? n_ : (n_ * t / T) / 8 * 8);
      for (std::size_t t = 0; t < T; ++t) {
        const std::size_t c0 = chunks_.size();
        for (std::size_t f = cut_[t]; f < cut_[t + 1]; f += tile_)
          chunks_.push_back({f, std::min(tile_, cut_[t + 1] - f)});
        // Every mode of a chunk in one item: the modes' shared transitions are computed once.
        for (std::size_t c = c0; c < chunks_.size(); ++c) plan_[t].push_back({false, M_, c});
      }
    }
    if (pieces_.size() < M_ * chunks_.size()) pieces_.resize(M_ * chunks_.size());
  }

  // Between two stages: move the cuts so that every thread is expected to finish the next stage
  // at the same time, from its measured seconds per state (the cost varies along the grid and
  // with what else runs on its core) and its root searches. Why it cannot change the solution:
  // a state's result does not depend on which thread computes it or how it is chunked (tested).
  void rebalance() {
    const std::size_t T = team_;
    double inv = 0, lag = 0;
    for (std::size_t t = 0; t < T; ++t) {
      Worker& w = workers_[t];
      // Seconds per state of a range (all modes), from what the thread did, taken items included.
      const double d = w.relax_s * static_cast<double>(M_) / static_cast<double>(std::max<std::size_t>(1, w.states));
      const bool first = !(w.per_state_s > 0);
      w.per_state_s = first ? d : w.per_state_s + 0.3 * (d - w.per_state_s);  // smoothed: one stage is noisy
      w.fixed_s = first ? w.root_s : w.fixed_s + 0.3 * (w.root_s - w.fixed_s);
      if (!(w.per_state_s > 0)) return;
      inv += 1.0 / w.per_state_s;
      lag += w.fixed_s / w.per_state_s;
    }
    // Every thread done at tau: sum over t of (tau - fixed_t) / per_state_t = n.
    const double tau = (static_cast<double>(n_) + lag) / inv;
    std::vector<std::size_t>& cut = scratch_cut_;
    cut.assign(T + 1, 0);
    double at = 0;
    for (std::size_t t = 0; t + 1 < T; ++t) {
      const double want = std::max(64.0, (tau - workers_[t].fixed_s) / workers_[t].per_state_s);
      const double now = static_cast<double>(cut_[t + 1] - cut_[t]);
      at += now + 0.5 * (want - now);  // half the step: the measurement lags one stage
      const double lo = static_cast<double>(cut[t] + 64), hi = static_cast<double>(n_ - 64 * (T - 1 - t));
      cut[t + 1] = static_cast<std::size_t>(std::clamp(at, lo, hi)) / 8 * 8;
      at = static_cast<double>(cut[t + 1]);
    }
    cut[T] = n_;
    if (cut != cut_) {
      cut_.swap(cut);
      make_plan();
    }
  }

  void terminal() {
    for (std::size_t m = 0; m < M_; ++m) {
      for (std::size_t i = 0; i < n_; ++i) {
        const double x = g_.at(i);
        Jn_[m * n_ + i] = (x >= P_.terminal_low - 1e-12 && x <= P_.terminal_high + 1e-12) ? 0.0 : kInf;
      }
      bn_[m] = exact_ ? std::max(P_.terminal_low, g_.x0) : -kInf;
      Jbn_[m] = bn_[m] <= std::min(P_.terminal_high, g_.last()) ? 0.0 : kInf;
      if (!(Jbn_[m] < kInf)) bn_[m] = kInf;
      s_.boundary[P_.stages * M_ + m] = bn_[m];
    }
  }

  // The kernel's arguments for every allowed control of stage k_ (serial: between two stages).
  void begin_stage() {
    for (std::size_t t = 0; t < team_; ++t) next_[t].value.store(0, std::memory_order_relaxed);
    for (std::size_t m = 0; m < M_; ++m) {
      allowed_[m].clear();
      for (std::size_t u = 0; u < P_.controls; ++u) {
        const double c = P_.cost(k_, m, u);
        if (!(c < kInf)) continue;
        const std::size_t mn = P_.next_mode(k_, m, u);
        const double b = bn_[mn];
        kernel::Relax r;
        r.n = n_;
        r.jn = &Jn_[mn * n_];
        r.x0 = g_.x0;
        r.inv_dx = 1.0 / g_.dx;
        // No finite boundary (none, or none found): plain interpolation decides.
        r.x_min = std::isfinite(b) ? b - 1e-12 * std::max(1.0, std::fabs(b)) : -kInf;
        // The cell holding the boundary point is interpolated from the boundary's own cost-to-go
        // (detail::cost_to_go), in relax(), for the states the kernel defers.
        const double bs = std::isfinite(b) ? (b - g_.x0) * r.inv_dx : -1.0;
        const std::size_t bcell = bs >= 0 && bs < static_cast<double>(n_ - 1) ? static_cast<std::size_t>(bs) : n_;
        if (bcell < n_ && g_.at(bcell) < b) {
          r.defer_lo = bcell == 0 ? -kInf : static_cast<double>(bcell);
          r.defer_hi = bcell == n_ - 2 ? kInf : static_cast<double>(bcell + 1);
        }
        r.cost = c;
        r.u = static_cast<double>(u);
        r.none = static_cast<double>(Policy::kNone);
        allowed_[m].push_back({r, u, mn, kOwn, P_.admissible_below ? P_.admissible_below(k_, m, u) : n_});
      }
    }
    // Transitions used by more than one (mode, control) get a slot (in order of first use).
    slots_ = 0;
    if (!P_.transition) return;
    // Sorted (transition, order of use) pairs: the uses of one transition are neighbours. Why not
    // a search per pair: a stage can have modes x controls of 10^3 and more (11 x 81).
    // (The vectors are members, so that the serial step between two stages allocates nothing.)
    std::vector<std::pair<std::size_t, std::size_t>>& sorted = scratch_sorted_;
    sorted.clear();
    for (std::size_t m = 0; m < M_; ++m)
      for (const Allowed& a : allowed_[m]) sorted.push_back({P_.transition(k_, m, a.u), sorted.size()});
    std::sort(sorted.begin(), sorted.end());
    const std::size_t uses = sorted.size();
    // A slot per transition used twice or more, in order of first use (a use's slot: its group's).
    std::vector<std::size_t>& group_first = scratch_first_;
    std::vector<std::size_t>& group_size = scratch_size_;
    group_first.resize(uses);
    group_size.resize(uses);
    for (std::size_t q = 0, e; q < sorted.size(); q = e) {
      for (e = q; e < sorted.size() && sorted[e].first == sorted[q].first;) ++e;
      for (std::size_t r = q; r < e; ++r) {
        group_first[sorted[r].second] = sorted[q].second;  // the first use (lowest order)
        group_size[sorted[r].second] = e - q;
      }
    }
    std::vector<std::size_t>& slot_of = scratch_slot_;
    slot_of.assign(uses, kOwn);  // by first use
    std::size_t i = 0;
    for (std::size_t m = 0; m < M_; ++m)
      for (Allowed& a : allowed_[m]) {
        const std::size_t f = group_first[i], size = group_size[i];
        ++i;
        if (size < 2) continue;
        if (slot_of[f] == kOwn && slots_ < kMaxShared) slot_of[f] = slots_++;
        a.slot = slot_of[f];
      }
    for (Worker& w : workers_)
      if (w.shared_done.size() < slots_) {
        w.shared_x.resize(slots_ * tile_);
        w.shared_extra.resize(slots_ * tile_);
        w.shared_done.resize(slots_);
        w.shared_any.resize(slots_);
      }
  }

  // The lowest state of stage k_, mode m from which some control reaches the next stage's
  // boundary, and the cost-to-go there.
  void boundary(std::size_t m) {
    const std::size_t k = k_;
    double bk = kInf, Jbk = kInf;
    for (std::size_t u = 0; u < P_.controls; ++u) {
      const double c = P_.cost(k, m, u);
      if (!(c < kInf)) continue;
      const double target = bn_[P_.next_mode(k, m, u)];
      if (!(target < kInf)) continue;
      auto f = [&](double x) { return P_.next_one(k, m, u, x); };
      const double lo = g_.x0, hi = g_.last();
      const double fhi = f(hi);
      if (!(fhi >= target)) continue;  // even from the top no way
      const double flo = f(lo);
      const double b = flo >= target ? lo : lowest_reaching(f, lo, hi, flo, fhi, target);
      if (b < bk) bk = b;
    }
    if (bk < kInf) {
      for (std::size_t u = 0; u < P_.controls; ++u) {
        const double c = P_.cost(k, m, u);
        if (!(c < kInf)) continue;
        const std::size_t mn = P_.next_mode(k, m, u);
        double x = P_.next_one(k, m, u, bk);
        if (x < bn_[mn] && x > bn_[mn] - 1e-7) x = bn_[mn];  // root-search round-off onto the boundary
        Jbk = std::min(Jbk, c + cost_to_go(g_, &Jn_[mn * n_], bn_[mn], Jbn_[mn], x));
      }
      if (!(Jbk < kInf)) bk = kInf;
    }
    bk_[m] = bk;
    Jbk_[m] = Jbk;
  }

  // Every allowed control of mode m (m == M_: of every mode, in mode order) over one chunk of
  // states. Why chunks: all controls of a chunk run while its battery data, successors and running
  // minimum are in the core's first-level cache; a transition shared by several (mode, control)
  // pairs is computed once per chunk (Problem::transition).
  void relax(std::size_t m_item, std::size_t c, Worker& w) {
    const std::size_t first = chunks_[c].first, count = chunks_[c].count;
    std::fill(w.shared_done.begin(), w.shared_done.end(), char{0});
    const std::size_t m0 = m_item == M_ ? 0 : m_item, m1 = m_item == M_ ? M_ : m_item + 1;
    for (std::size_t m = m0; m < m1; ++m) {
      double* jk = &Jk_[m * n_];
      // Until a control has covered the whole chunk, jk and best hold nothing (Relax::fresh).
      bool fresh = true;
      auto fill = [&] {
        std::fill(jk + first, jk + first + count, kInf);
        std::fill(w.best.begin(), w.best.begin() + static_cast<long>(count), static_cast<double>(Policy::kNone));
        fresh = false;
      };
      for (const Allowed& a : allowed_[m]) {
        // The chunk's states that may use this control (Problem::admissible_below): none, no work.
        const std::size_t usable = a.below <= first ? 0 : std::min(count, a.below - first);
        if (usable == 0) continue;
        if (fresh && usable < count) fill();
        const bool own = a.slot == kOwn;
        double* xn = own ? w.xn.data() : &w.shared_x[a.slot * tile_];
        double* ex = own ? w.extra.data() : &w.shared_extra[a.slot * tile_];
        bool extra = false;
        if (own || !w.shared_done[a.slot]) {
          const std::size_t n = own ? usable : count;  // a shared one serves other pairs' states too
          if (P_.next_range_extra)
            extra = P_.next_range_extra(k_, m, a.u, first, n, xn, ex);
          else if (P_.next_range)
            P_.next_range(k_, m, a.u, first, n, xn);
          else
            P_.next(k_, m, a.u, xn);
          if (!own) {
            w.shared_done[a.slot] = 1;
            w.shared_any[a.slot] = extra;
          }
        } else {
          extra = w.shared_any[a.slot] != 0;
        }
        kernel::Relax r = a.r;
        r.first = first;
        r.count = usable;
        r.x = xn;
        r.jk = jk + first;
        r.best = w.best.data();
        r.cost_i = extra ? ex : nullptr;
        r.fresh = fresh;
        fresh = false;
        const std::size_t nd = (extra ? kernel::relax_scalar : relax_)(r, w.deferred.data());
        for (std::size_t d = 0; d < nd; ++d) {
          const std::size_t i = w.deferred[d];
          const double j =
              cost_to_go(g_, r.jn, bn_[a.mn], Jbn_[a.mn], xn[i - first]) + r.cost + (extra ? ex[i - first] : 0.0);
          if (j < jk[i]) {
            jk[i] = j;
            w.best[i - first] = r.u;
          }
        }
      }
      if (fresh) fill();  // no control ran
      Piece& p = pieces_[m * chunks_.size() + c];
      Policy::runs_of(w.best.data(), first, count, p.runs);
      p.infeasible = kernel::count_infinite(jk + first, count);
      p.evaluations = count * allowed_[m].size();
    }
  }

  // Serial, on the last thread to finish stage k_: join its pieces, move on to stage k_ - 1.
  void end_stage() {
    const std::size_t nc = chunks_.size();
    for (std::size_t m = 0; m < M_; ++m) {
      s_.policy.begin_row(m * P_.stages + k_);
      for (std::size_t c = 0; c < nc; ++c) {
        const Piece& p = pieces_[m * nc + c];
        s_.policy.append_runs(p.runs);
        s_.infeasible_states[k_] += p.infeasible;
        s_.evaluations += p.evaluations;
      }
      s_.policy.end_row();
      if (!exact_) bk_[m] = -kInf, Jbk_[m] = 0.0;
      s_.boundary[k_ * M_ + m] = bk_[m];
    }
    std::swap(Jn_, Jk_);
    std::swap(bn_, bk_);
    std::swap(Jbn_, Jbk_);
    keep(k_);
    if (k_ == 0 || error_.failed()) {
      done_ = true;
      return;
    }
    --k_;
    if (team_ > 1 && ranged()) rebalance();
    begin_stage();
  }

  // The thread's own items first, then (when a partner lags, e.g. descheduled on a busy machine)
  // the items its partners have not begun, taken from the same counters: each item runs once.
  void work(std::size_t id) {
    Worker& w = workers_[id];
    while (!done_) {
      auto t0 = std::chrono::steady_clock::now();
      w.root_s = 0;
      w.states = 0;
      for (std::size_t k = 0; k < team_; ++k) {
        const std::size_t v = (id + k) % team_;
        const std::vector<Item>& plan = plan_[v];
        for (std::size_t i; (i = next_[v].value.fetch_add(1, std::memory_order_relaxed)) < plan.size();) {
          const Item& it = plan[i];
          try {
            if (it.root) {
              boundary(it.m);
              if (team_ > 1) {
                const auto t1 = std::chrono::steady_clock::now();
                w.root_s += std::chrono::duration<double>(t1 - t0).count();
                t0 = t1;
              }
            } else {
              relax(it.m, it.c, w);
              w.states += chunks_[it.c].count * (it.m == M_ ? M_ : 1);
            }
          } catch (...) {
            // The first failure in (root searches, then modes and states) order is the one reported.
            error_.record(it.root ? it.m : M_ + (it.m == M_ ? it.c : it.m * chunks_.size() + it.c),
                          std::current_exception());
          }
        }
      }
      if (team_ > 1) w.relax_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      barrier_->arrive_and_wait([this] {
        try {
          end_stage();
        } catch (...) {
          error_.record(M_ + M_ * chunks_.size(), std::current_exception());
          done_ = true;
        }
      });
    }
  }

  threads::Share share_;  // counted while the solver exists
  const Problem& P_;
  const Grid& g_;
  Solution& s_;
  const std::size_t n_, M_;
  const bool exact_;
  kernel::RelaxFn relax_ = nullptr;
  std::size_t tile_ = 0, team_ = 1, k_ = 0;
  std::vector<Chunk> chunks_;            // in state order
  std::vector<std::size_t> cut_;         // thread t's states: cut_[t] .. cut_[t+1] - 1 (with next_range)
  std::vector<std::vector<Item>> plan_;  // per thread
  // begin_stage()'s and rebalance()'s working vectors, kept from stage to stage.
  std::vector<std::pair<std::size_t, std::size_t>> scratch_sorted_;
  std::vector<std::size_t> scratch_first_, scratch_size_, scratch_slot_, scratch_cut_;
  std::vector<Piece> pieces_;
  std::vector<Worker> workers_;
  std::vector<double> Jk_, bk_, Jbk_;
  std::vector<std::vector<Allowed>> allowed_;
  std::size_t slots_ = 0;                // shared transitions of stage k_ (begin_stage)
  threads::Barrier* barrier_ = nullptr;  // run()'s, while it runs
  struct alignas(64) Counter {           // one cache line each: the owners take from them all the time
    std::atomic<std::size_t> value{0};
  };
  std::unique_ptr<Counter[]> next_;  // per thread: the next item of its plan to hand out
  threads::FirstError error_;
  bool done_ = false;  // written by end_stage() only, read after the barrier
};

}  // namespace detail

inline Solution solve_problem(const Problem& P) {
  const Grid& g = P.grid;
  if (P.controls == 0 || P.controls > Policy::kMaxControls)
    throw std::invalid_argument("DP: 1.." + std::to_string(Policy::kMaxControls) + " controls");
  if (g.n < 2) throw std::invalid_argument("DP: the state grid needs at least two points");
  if (P.modes == 0) throw std::invalid_argument("DP: at least one mode");
  Solution s;
  s.grid = g;
  s.stages = P.stages;
  s.controls = P.controls;
  s.modes = P.modes;
  s.policy.reset(P.modes * P.stages);
  s.infeasible_states.assign(P.stages, 0);
  s.boundary.assign((P.stages + 1) * P.modes, kInf);
  detail::Solver solver(P, s);
  solver.run();
  s.J0 = std::move(solver.Jn_);
  s.J0_boundary = std::move(solver.bn_);
  s.J0b = std::move(solver.Jbn_);
  return s;
}
/// Compatibility form of solve_problem() without an exact boundary.
inline Solution solve_modes(const Grid& g, std::size_t stages, std::size_t modes, std::size_t controls,
                            const std::function<void(std::size_t, std::size_t, std::size_t, double*)>& next,
                            const std::function<double(std::size_t, std::size_t, std::size_t)>& cost,
                            const std::function<std::size_t(std::size_t, std::size_t)>& next_mode,
                            const std::function<bool(double)>& terminal_ok) {
  // terminal_ok is sampled on the grid: the lowest and highest accepted nodes bound it.
  Problem P;
  P.grid = g;
  P.stages = stages;
  P.modes = modes;
  P.controls = controls;
  P.next = next;
  P.cost = cost;
  P.next_mode = [next_mode](std::size_t, std::size_t m, std::size_t u) { return next_mode(m, u); };
  double lo = kInf, hi = -kInf;
  for (std::size_t i = 0; i < g.n; ++i)
    if (terminal_ok(g.at(i))) {
      lo = std::min(lo, g.at(i));
      hi = std::max(hi, g.at(i));
    }
  P.terminal_low = lo;
  P.terminal_high = hi;
  return solve_problem(P);
}

/// Cost-to-go of a solution at stage 0, mode m, state x (boundary-aware).
inline double value_at(const Solution& s, std::size_t m, double x) {
  return detail::cost_to_go(s.grid, s.J0_of(m), s.J0_boundary.empty() ? -kInf : s.J0_boundary[m],
                            s.J0b.empty() ? kInf : s.J0b[m], x);
}

/// Cost-to-go of stage k (kept with Problem::keep_cost_to_go), mode m, at state x (boundary-aware).
inline double value_at_stage(const Solution& s, std::size_t k, std::size_t m, double x) {
  const std::size_t i = k * s.modes + m;
  return detail::cost_to_go(s.grid, &s.J_all[i * s.grid.n], s.b_all[i], s.Jb_all[i], x);
}

/// The one-mode DP.
inline Solution solve(const Grid& g, std::size_t stages, std::size_t controls,
                      const std::function<void(std::size_t, std::size_t, double*)>& next,
                      const std::function<double(std::size_t, std::size_t)>& cost,
                      const std::function<bool(double)>& terminal_ok) {
  return solve_modes(
      g, stages, 1, controls, [&](std::size_t k, std::size_t, std::size_t u, double* out) { next(k, u, out); },
      [&](std::size_t k, std::size_t, std::size_t u) { return cost(k, u); },
      [](std::size_t, std::size_t) { return std::size_t{0}; }, terminal_ok);
}

}  // namespace hevsim_dp
