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
/// Value nodes of one YAML document after aliases are expanded (aliases count once per use).
constexpr std::size_t kYamlNodes = 100000;
/// Nesting depth of maps and lists in one YAML document.
constexpr std::size_t kYamlDepth = 64;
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
