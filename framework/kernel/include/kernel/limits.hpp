#pragma once
/// Kernel-private: the sizes the kernel accepts (scenario files, --set values, runs), checked before
/// anything of that size is allocated.
/// Each limit is stated in the error that refuses an input beyond it, and listed in docs/reliability.md.
#include <cstddef>

namespace hevsim::limits {

// Why these values: each is 10-1000 times what the shipped scenarios, data and matrices need,
// and small enough that an input at the limit costs seconds and at most a few hundred MB.

/// Scenario, component and matrix files (YAML), and a `--set` value.
constexpr std::size_t kYamlFileBytes = 1u << 20;  // 1 MiB
// Every configuration value tree, whatever its source (a YAML file, a `--set` value, the tree
// `extends:` and `--set` merge, a Python dict), is held to these while it is built
// (kernel/tree_limits.hpp), so an input beyond one is refused before the tree it would make exists.
/// Value nodes of one tree (in YAML: aliases expanded, each use counting its whole anchored value).
constexpr std::size_t kValueNodes = 100000;
/// Nesting depth of maps and lists in one tree.
constexpr std::size_t kValueDepth = 64;
/// Items of one list, keys of one map.
constexpr std::size_t kValueItems = 10000;
/// Bytes of one scalar or key (UTF-8).
constexpr std::size_t kValueStringBytes = 64u << 10;  // 64 KiB
/// Bytes a tree holds: its scalars and keys and the source name each node is marked with.
constexpr std::size_t kValueBytes = 32u << 20;  // 32 MiB
/// Length of an `extends:` chain (a file extending a file extending ...).
constexpr std::size_t kExtendsDepth = 32;
/// Files read through `extends:` for one scenario, counting a file each time it is read.
constexpr std::size_t kExtendsFiles = 256;
/// Time-step intervals of one run (cycle duration / simulation.time_step_s).
constexpr std::size_t kRunIntervals = 2000000;
/// Runs of one procedure, whatever it declares (Procedure::max_runs()).
constexpr std::size_t kProcedureRuns = 1000;
/// Intervals of all the runs of one procedure together.
constexpr std::size_t kProcedureIntervals = 20000000;
/// Diagnostics printed for one command; the rest are counted.
constexpr std::size_t kPrintedDiagnostics = 50;

}  // namespace hevsim::limits
