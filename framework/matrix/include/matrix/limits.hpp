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
/// Values (numbers, strings, lists, objects) of a JSON file read by `hevsim matrix`, counted while it
/// is parsed. A results file of kMatrixCases cases with 40 metrics each stays within it.
constexpr std::size_t kJsonValues = 500000;
// Items of one JSON list and keys of one JSON object: at most kMatrixCases (below).
/// Cases of one matrix (the axes' product before exclusions, plus explicit cases); also the ids
/// and rows of a results file (counted while it is parsed) and the rows `matrix merge` gathers.
constexpr std::size_t kMatrixCases = 10000;

}  // namespace hevsim::limits
