#pragma once
/// strategy.dp's own limits (plugin-internal): the sizes of one solve, checked before its tables are
/// allocated.
/// Each limit is stated in the error that refuses an input beyond it, and listed in docs/reliability.md.
#include <cstddef>

namespace hevsim::limits {

// Why these values: each is 10-1000 times what the shipped scenarios, data and matrices need,
// and small enough that an input at the limit costs seconds and at most a few hundred MB.

/// strategy.dp: SOC grid points ((soc_max - soc_min) / soc_resolution + 1).
constexpr std::size_t kDpSocPoints = 100001;
/// strategy.dp: SOC points x stages x gen-set modes of one solve.
constexpr std::size_t kDpGridPoints = 200000000;

/// strategy.dp: stages x modes x controls of one solve (each keeps its cost and battery powers).
constexpr std::size_t kDpStageControls = 10000000;

}  // namespace hevsim::limits
