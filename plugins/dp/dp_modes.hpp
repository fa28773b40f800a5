#pragma once
// strategy.dp without a battery (a conventional car): the state is the powertrain's mode alone, so
// the cost-to-go (eq. 11 without the SOC) is one backward pass over stages s = S-1 .. 0:
//   J(S, m) = 0,  J(s, m) = min_u [ cost(s, m, u) + J(s + 1, next(s, m, u)) ]
// and the policy is the minimising u per (stage, mode) (the first of equals; 255 where none is
// admissible, cost +inf).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace hevsim_dp {

struct ModePolicy {
  std::vector<std::uint8_t> u;     ///< stages x modes
  std::vector<double> cost_to_go;  ///< (stages + 1) x modes
};

template <class Cost, class Next>
ModePolicy solve_modes(std::size_t stages, std::size_t modes, std::size_t controls, Cost&& cost, Next&& next) {
  ModePolicy p;
  p.u.assign(stages * modes, 255);
  p.cost_to_go.assign((stages + 1) * modes, 0.0);
  for (std::size_t s = stages; s-- > 0;)
    for (std::size_t m = 0; m < modes; ++m) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t u = 0; u < controls; ++u) {
        const double c = cost(s, m, u) + p.cost_to_go[(s + 1) * modes + next(s, m, u)];
        if (c < best) {
          best = c;
          p.u[s * modes + m] = static_cast<std::uint8_t>(u);
        }
      }
      p.cost_to_go[s * modes + m] = best;
    }
  return p;
}

}  // namespace hevsim_dp
