#pragma once
/// The sizes the matrix library accepts (matrix files' cases, results files), checked before
/// anything of that size is allocated.
/// Each limit is stated in the error that refuses an input beyond it, and listed in docs/reliability.md.
#include <cstddef>

namespace hevsim::limits {

// Why these values: each is 10-1000 times what the shipped scenarios, data and matrices need,
// and small enough that an input at the limit costs seconds and at most a few hundred MB.

/// results.json, baselines, case.json and summary.json files read by `hevsim matrix`.
constexpr std::size_t kResultsFileBytes = 64u << 20;  // 64 MiB
/// Nesting depth of a JSON file read by `hevsim matrix`.
constexpr std::size_t kJsonDepth = 64;
/// Cases of one matrix (the axes' product before exclusions, plus explicit cases).
constexpr std::size_t kMatrixCases = 10000;

}  // namespace hevsim::limits
