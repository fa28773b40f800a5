#pragma once
// The DP's policy store: the optimal control of every (mode, stage, state) as runs along the SOC
// grid. Plugin-internal (also compiled into the tests).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dp_kernel.hpp"

namespace hevsim_dp {

/// The optimal control of every (mode, stage, state), stored as runs: along the SOC grid the
/// optimal control changes only at a few thresholds (about 3 runs per stage on the paper's
/// problems), so a row of n states takes a few bytes instead of n. Why: a dense byte table of the
/// large benchmark is 56 MB whose first touch (page faults, zeroing) cost more than a sixth of the
/// solve; the runs are built from the solver's argmin row in the same pass that counts infeasible
/// states.
class Policy {
 public:
  /// A control index. Why 16 bits: a product of control variables (engine speed x torque) passes
  /// 255 points; a run is 8 bytes either way (the start's alignment).
  using Index = std::uint16_t;
  static constexpr Index kNone = 65535;  ///< no feasible control
  static constexpr std::size_t kMaxControls = 65534;
  /// A stretch of states with one control, from state `start` to the next run's start.
  struct Run {
    std::uint32_t start;
    Index u;
  };
  /// The maximal runs of best[0..count) (control indices as doubles, kNone = none), the first
  /// starting at state `from`; `out` is replaced. Why a separate step: each thread of the solver
  /// builds the runs of its own piece of a row, and the pieces are joined in state order.
  static void runs_of(const double* best, std::size_t from, std::size_t count, std::vector<Run>& out) {
    out.clear();
    if (count == 0) return;
    out.push_back({static_cast<std::uint32_t>(from), static_cast<Index>(best[0])});
    // Most pieces are one run throughout: a vectorised scan says so.
    if (kernel::count_changes(best, count) == 0) return;
    for (std::size_t i = 1; i < count; ++i)
      if (best[i] != best[i - 1]) out.push_back({static_cast<std::uint32_t>(from + i), static_cast<Index>(best[i])});
  }

  void reset(std::size_t rows) {
    off_.assign(rows, 0);
    len_.assign(rows, 0);
    start_.clear();
    u_.clear();
  }
  /// Row `row` in consecutive pieces: begin_row(), then append(best, from, count) for states
  /// from .. from + count - 1 in order (or append_runs() with the runs of such a piece), then end_row().
  void begin_row(std::size_t row) {
    row_ = row;
    off_[row] = static_cast<std::uint32_t>(start_.size());
  }
  void append(const double* best, std::size_t from, std::size_t count) {
    runs_of(best, from, count, scratch_);
    append_runs(scratch_);
  }
  /// The runs of the next piece of the row; a run that continues the row's last control merges with it.
  void append_runs(const std::vector<Run>& runs) {
    for (const Run& r : runs)
      if (start_.size() == off_[row_] || u_.back() != r.u) {
        start_.push_back(r.start);
        u_.push_back(r.u);
      }
  }
  void end_row() { len_[row_] = static_cast<std::uint32_t>(start_.size() - off_[row_]); }
  /// The whole row at once.
  void set_row(std::size_t row, const double* best, std::size_t n) {
    begin_row(row);
    append(best, 0, n);
    end_row();
  }
  Index at(std::size_t row, std::size_t i) const {
    const auto b = start_.begin() + off_[row], e = b + len_[row];
    return u_[static_cast<std::size_t>(std::upper_bound(b, e, static_cast<std::uint32_t>(i)) - start_.begin()) - 1];
  }
  std::size_t runs() const { return start_.size(); }
  std::size_t rows() const { return off_.size(); }
  bool operator==(const Policy& o) const {
    if (rows() != o.rows()) return false;
    for (std::size_t r = 0; r < rows(); ++r) {
      if (len_[r] != o.len_[r]) return false;
      for (std::uint32_t j = 0; j < len_[r]; ++j)
        if (start_[off_[r] + j] != o.start_[o.off_[r] + j] || u_[off_[r] + j] != o.u_[o.off_[r] + j]) return false;
    }
    return true;
  }

 private:
  std::vector<std::uint32_t> off_, len_, start_;
  std::vector<Index> u_;
  std::vector<Run> scratch_;
  std::size_t row_ = 0;
};

}  // namespace hevsim_dp
