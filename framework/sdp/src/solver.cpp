// Value iteration over (driving state, mode, SOC): see sdp/solver.hpp for the equations.
#include "sdp/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "dp/dp_threads.hpp"

namespace hevsim::sdp {

const char* to_string(Criterion c) {
  switch (c) {
    case Criterion::discounted:
      return "discounted";
    case Criterion::average:
      return "average";
    case Criterion::finite:
      return "finite";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint16_t kNone = 0xffff;

void check(const Problem& P) {
  const std::size_t n = P.grid.n, t = P.states * P.modes * P.controls;
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("SDP problem: ") + what);
  };
  need(n >= 2 && P.grid.dx > 0, "the SOC grid needs two or more points");
  need(P.states > 0 && P.modes > 0 && P.controls > 0 && P.controls < kNone, "states, modes and 1..65534 controls");
  need(P.row.size() == P.states + 1 && P.row.front() == 0 && P.row.back() == P.col.size() &&
           P.prob.size() == P.col.size(),
       "the chain's rows");
  for (std::size_t s = 0; s < P.states; ++s) {
    need(P.row[s] < P.row[s + 1], "every driving state needs a successor");
    for (std::size_t j = P.row[s]; j < P.row[s + 1]; ++j) need(P.col[j] < P.states, "a successor out of range");
  }
  need(P.allowed.size() == t && P.mode_after.size() == t, "the (state, mode, control) tables");
  need(P.next.size() == t * n && P.cost.size() == t * n, "the (state, mode, control, SOC) tables");
  for (std::size_t sm = 0; sm < P.states * P.modes; ++sm) {
    bool any = false;
    for (std::size_t u = 0; u < P.controls; ++u) {
      any = any || P.allowed[sm * P.controls + u];
      need(P.mode_after[sm * P.controls + u] < P.modes, "a next mode out of range");
    }
    need(any, "every (driving state, mode) needs an allowed control");
  }
  if (P.criterion == Criterion::discounted) need(P.discount > 0 && P.discount < 1, "a discount factor in (0, 1)");
  if (P.criterion == Criterion::average) need(P.discount == 1, "the average criterion has no discount");
  if (P.criterion == Criterion::finite) {
    need(P.discount > 0 && P.discount <= 1, "a discount factor in (0, 1]");
    need(P.terminal.empty() || P.terminal.size() == P.states * P.modes * n, "the terminal values");
  }
}

/// The solver's state: each successor as a grid cell and a weight (computed once), the values.
class Iteration {
 public:
  explicit Iteration(const Problem& P)
      : P_(P), n_(P.grid.n), M_(P.modes), U_(P.controls), gamma_(P.criterion == Criterion::average ? 1.0 : P.discount) {
    const std::size_t nodes = P.next.size();
    cell_.resize(nodes);
    w_.resize(nodes);
    for (std::size_t j = 0; j < nodes; ++j) {
      double s = (P.next[j] - P.grid.x0) / P.grid.dx;
      s = std::clamp(s, 0.0, static_cast<double>(n_ - 1));
      std::size_t c = static_cast<std::size_t>(s);
      if (c > n_ - 2) c = n_ - 2;
      cell_[j] = static_cast<std::uint32_t>(c);
      w_[j] = s - static_cast<double>(c);
    }
    // The controls each (s, m) relaxes: the allowed ones, less those whose step is an earlier
    // control's, bit for bit (a gen-set warming up does the same under every power command);
    // ties go to the lowest index anyway, so dropping them changes nothing.
    active_row_.push_back(0);
    for (std::size_t sm = 0; sm < P.states * M_; ++sm) {
      const std::size_t first = active_.size();
      for (std::size_t u = 0; u < U_; ++u) {
        const std::size_t t = sm * U_ + u;
        if (!P.allowed[t]) continue;
        bool dup = false;
        for (std::size_t a = first; a < active_.size() && !dup; ++a) dup = same_step(P, active_[a], t);
        if (!dup) active_.push_back(static_cast<std::uint32_t>(t));
      }
      active_row_.push_back(static_cast<std::uint32_t>(active_.size()));
    }
    const std::size_t values = P.states * M_ * n_;
    V_.assign(values, 0.0);
    if (P.criterion == Criterion::finite && !P.terminal.empty()) V_ = P.terminal;
    E_.resize(values);
    Vn_.resize(values);
    policy_.resize(values);
  }

  /// E(s, ., .) = sum_j p_j V(col_j, ., .) - shift, for s in [s0, s1).
  void expect(std::size_t s0, std::size_t s1) {
    const std::size_t w = M_ * n_;
    for (std::size_t s = s0; s < s1; ++s) {
      double* e = &E_[s * w];
      std::fill(e, e + w, -shift_);
      for (std::size_t j = P_.row[s]; j < P_.row[s + 1]; ++j) {
        const double p = P_.prob[j];
        const double* v = &V_[P_.col[j] * w];
        for (std::size_t i = 0; i < w; ++i) e[i] += p * v[i];
      }
    }
  }

  /// Vn = T V for s in [s0, s1); the range of Vn - V (the true V: stored minus shift).
  void relax(std::size_t s0, std::size_t s1, double& dmin, double& dmax) {
    dmin = kInf;
    dmax = -kInf;
    for (std::size_t s = s0; s < s1; ++s)
      for (std::size_t m = 0; m < M_; ++m) {
        const std::size_t out = (s * M_ + m) * n_;
        double* best = &Vn_[out];
        std::uint16_t* arg = &policy_[out];
        std::fill(best, best + n_, kInf);
        std::fill(arg, arg + n_, kNone);
        for (std::uint32_t a = active_row_[s * M_ + m]; a < active_row_[s * M_ + m + 1]; ++a) {
          const std::size_t t = active_[a], u = t % U_;
          const double* e = &E_[(s * M_ + P_.mode_after[t]) * n_];
          const std::uint32_t* c = &cell_[t * n_];
          const double* w = &w_[t * n_];
          const double* cost = &P_.cost[t * n_];
          for (std::size_t i = 0; i < n_; ++i) {
            const double el = e[c[i]];
            const double q = cost[i] + gamma_ * (el + w[i] * (e[c[i] + 1] - el));
            if (q < best[i]) {
              best[i] = q;
              arg[i] = static_cast<std::uint16_t>(u);
            }
          }
        }
        const double* v = &V_[out];
        for (std::size_t i = 0; i < n_; ++i) {
          const double d = best[i] - (v[i] - shift_);
          dmin = std::min(dmin, d);
          dmax = std::max(dmax, d);
        }
      }
  }

  /// Serial, between iterations: Vn becomes V (with its shift for the average criterion).
  void advance() {
    std::swap(V_, Vn_);
    if (P_.criterion == Criterion::average) shift_ = V_[n_ / 2];  // the reference state (s 0, mode 0, middle)
  }

  /// The values as Solution::value states them.
  std::vector<double> values(double offset) const {
    std::vector<double> out(V_.size());
    for (std::size_t i = 0; i < V_.size(); ++i) out[i] = V_[i] - shift_ + offset;
    return out;
  }
  std::vector<std::uint16_t>& policy() { return policy_; }

 private:
  const Problem& P_;
  const std::size_t n_, M_, U_;
  const double gamma_;
  static bool same_step(const Problem& P, std::size_t a, std::size_t b) {
    const std::size_t n = P.grid.n;
    return P.mode_after[a] == P.mode_after[b] && std::memcmp(&P.next[a * n], &P.next[b * n], n * sizeof(double)) == 0 &&
           std::memcmp(&P.cost[a * n], &P.cost[b * n], n * sizeof(double)) == 0;
  }

  std::vector<std::uint32_t> active_row_, active_;  // per (s, m): the (s, m, u) it relaxes
  std::vector<std::uint32_t> cell_;
  std::vector<double> w_, V_, E_, Vn_;
  std::vector<std::uint16_t> policy_;
  double shift_ = 0;  // the average criterion's V(ref): the true relative value is V_ - shift_
};

/// Whether the last update's span meets the stopping rule; fills the solution's report.
bool stop(const Problem& P, double dmin, double dmax, Solution& out) {
  out.residual = dmax - dmin;
  if (P.criterion == Criterion::finite) return out.iterations >= P.horizon;
  if (P.criterion == Criterion::average) {
    out.gain_low = dmin;
    out.gain_high = dmax;
    out.gain = 0.5 * (dmin + dmax);
    out.bound = out.residual;
  } else {
    out.bound = P.discount / (1 - P.discount) * out.residual;
  }
  out.converged = out.bound <= P.tolerance;
  return out.converged || out.iterations >= P.max_iterations;
}

}  // namespace

Solution solve(const Problem& P) {
  check(P);
  const auto t0 = std::chrono::steady_clock::now();
  Solution out;
  Iteration it(P);
  // At least 4 driving states per thread: a phase is a few microseconds per state.
  const std::size_t team =
      std::max<std::size_t>(1, std::min(hevsim_dp::threads::resolve(P.threads), (P.states + 3) / 4));
  out.threads = team;
  std::vector<std::size_t> cut(team + 1);
  for (std::size_t t = 0; t <= team; ++t) cut[t] = P.states * t / team;
  std::vector<double> dmin(team), dmax(team);
  bool done = P.criterion == Criterion::finite && P.horizon == 0;
  double lo = 0, hi = 0;
  if (!done) {
    hevsim_dp::threads::Barrier barrier(team);
    hevsim_dp::threads::run_team(team, [&](std::size_t w) {
      while (!done) {
        it.expect(cut[w], cut[w + 1]);
        barrier.arrive_and_wait([] {});
        it.relax(cut[w], cut[w + 1], dmin[w], dmax[w]);
        barrier.arrive_and_wait([&] {
          lo = *std::min_element(dmin.begin(), dmin.end());
          hi = *std::max_element(dmax.begin(), dmax.end());
          ++out.iterations;
          done = stop(P, lo, hi, out);
          it.advance();
        });
      }
    });
  }
  if (P.criterion == Criterion::finite) out.converged = true;
  // Discounted: the middle of MacQueen's bracket, gamma / (1 - gamma) (min + max) / 2 above T V.
  const double offset = P.criterion == Criterion::discounted && out.iterations > 0
                            ? P.discount / (1 - P.discount) * 0.5 * (lo + hi)
                            : 0.0;
  out.value = it.values(offset);
  out.policy = std::move(it.policy());
  if (out.iterations == 0) out.policy.assign(out.value.size(), kNone);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<double> expected_value(const Problem& P, const Solution& S) {
  const std::size_t w = P.modes * P.grid.n;
  std::vector<double> E(P.states * w, 0.0);
  for (std::size_t s = 0; s < P.states; ++s)
    for (std::size_t j = P.row[s]; j < P.row[s + 1]; ++j)
      for (std::size_t i = 0; i < w; ++i) E[s * w + i] += P.prob[j] * S.value[P.col[j] * w + i];
  return E;
}

void node_q(const Problem& P, const std::vector<double>& E, std::size_t s, std::size_t m, std::vector<double>& q) {
  const std::size_t n = P.grid.n;
  const double gamma = P.criterion == Criterion::average ? 1.0 : P.discount;
  q.assign(P.controls * n, kInf);
  for (std::size_t u = 0; u < P.controls; ++u) {
    const std::size_t t = (s * P.modes + m) * P.controls + u;
    if (!P.allowed[t]) continue;
    const double* e = &E[(s * P.modes + P.mode_after[t]) * n];
    for (std::size_t i = 0; i < n; ++i) {
      double x = std::clamp((P.next[t * n + i] - P.grid.x0) / P.grid.dx, 0.0, static_cast<double>(n - 1));
      std::size_t c = std::min(static_cast<std::size_t>(x), n - 2);
      const double wt = x - static_cast<double>(c);
      q[u * n + i] = P.cost[t * n + i] + gamma * (e[c] + wt * (e[c + 1] - e[c]));
    }
  }
}

}  // namespace hevsim::sdp
