// The decision tables of a solution (sdp/decisions.hpp).
#include "sdp/decisions.hpp"

#include <cmath>
#include <stdexcept>

namespace hevsim::sdp {
namespace {

/// Appends (x, u) to a row: a later SOC with another control, or the same SOC's control replaced.
void push(Decisions& d, std::size_t row_start, double x, std::uint16_t u) {
  const std::size_t n = d.soc.size();
  if (n > row_start && d.control[n - 1] == u) return;
  if (n > row_start && !(x > d.soc[n - 1])) {
    d.control[n - 1] = u;
    if (n - 1 > row_start && d.control[n - 2] == u) {  // now equal to the one before: merged
      d.soc.pop_back();
      d.control.pop_back();
    }
    return;
  }
  d.soc.push_back(x);
  d.control.push_back(u);
}

/// The minimiser of the lines a_u + b_u t at t (ties: the one lowest just after t, then the lowest
/// index), among the allowed ones.
std::size_t lowest(const std::vector<double>& a, const std::vector<double>& b, double t) {
  std::size_t best = a.size();
  for (std::size_t u = 0; u < a.size(); ++u) {
    if (!std::isfinite(a[u])) continue;
    if (best == a.size()) {
      best = u;
      continue;
    }
    const double qu = a[u] + b[u] * t, qb = a[best] + b[best] * t;
    if (qu < qb || (qu == qb && b[u] < b[best])) best = u;
  }
  return best;
}

/// The lower envelope of one cell's lines over t in [0, 1) into the row.
void cell(const std::vector<double>& a, const std::vector<double>& b, double x0, double dx, Decisions& d,
          std::size_t row_start) {
  double t = 0;
  std::size_t cur = lowest(a, b, 0.0);
  push(d, row_start, x0, static_cast<std::uint16_t>(cur));
  for (std::size_t guard = 0; guard <= a.size(); ++guard) {
    // The first line to cross below the current one after t.
    double tc = 1;
    std::size_t next = a.size();
    for (std::size_t u = 0; u < a.size(); ++u) {
      if (u == cur || !std::isfinite(a[u]) || !(b[u] < b[cur])) continue;
      const double x = (a[u] - a[cur]) / (b[cur] - b[u]);
      if (x > t && (x < tc || (x == tc && next < a.size() && b[u] < b[next]))) {
        tc = x;
        next = u;
      }
    }
    if (next == a.size()) return;
    // Why `next` and not the minimiser at tc: at the crossing both lines are equal, and rounding
    // could keep the old one and skip the crossing.
    t = tc;
    cur = next;
    push(d, row_start, x0 + t * dx, static_cast<std::uint16_t>(cur));
  }
}

}  // namespace

Decisions decision_tables(const Problem& P, const Solution& S) {
  const std::vector<double> E = expected_value(P, S);
  const std::size_t n = P.grid.n, U = P.controls;
  Decisions d;
  d.row.push_back(0);
  std::vector<double> q, a(U), b(U);
  for (std::size_t s = 0; s < P.states; ++s)
    for (std::size_t m = 0; m < P.modes; ++m) {
      node_q(P, E, s, m, q);
      const std::size_t start = d.soc.size();
      for (std::size_t i = 0; i + 1 < n; ++i) {
        for (std::size_t u = 0; u < U; ++u) {
          a[u] = q[u * n + i];
          b[u] = q[u * n + i + 1] - q[u * n + i];
        }
        cell(a, b, P.grid.at(i), P.grid.dx, d, start);
      }
      if (d.soc.size() == start) throw std::logic_error("SDP: a decision row without an entry");
      d.row.push_back(static_cast<std::uint32_t>(d.soc.size()));
    }
  return d;
}

std::uint16_t decide(const Decisions& d, std::size_t row, double x) {
  const std::uint32_t a = d.row[row], b = d.row[row + 1];
  std::uint32_t j = a;
  while (j + 1 < b && !(x < d.soc[j + 1])) ++j;
  return d.control[j];
}

}  // namespace hevsim::sdp
