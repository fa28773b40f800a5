#pragma once
/// The sizes hevsim accepts from files, checked before anything of that size is allocated. Each
/// limit is stated in the error that refuses an input beyond it, and listed in docs/reliability.md.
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
/// Data files plugins read (cycle traces, maps, test logs, tables).
constexpr std::size_t kDataFileBytes = 64u << 20;  // 64 MiB
/// Problems reported per data file before the reader stops.
constexpr std::size_t kDataFileDiagnostics = 10;
/// results.json, baselines, case.json and summary.json files read by `hevsim matrix`.
constexpr std::size_t kResultsFileBytes = 64u << 20;  // 64 MiB
/// Nesting depth of a JSON file read by `hevsim matrix`.
constexpr std::size_t kJsonDepth = 64;
/// Samples of one cycle trace as a plugin builds it (composites: segments x laps).
constexpr std::size_t kTraceSamples = 2000000;
/// Time-step intervals of one run (cycle duration / simulation.time_step_s).
constexpr std::size_t kRunIntervals = 2000000;
/// Cases of one matrix (the axes' product before exclusions, plus explicit cases).
constexpr std::size_t kMatrixCases = 10000;
/// strategy.dp: SOC grid points ((soc_max - soc_min) / soc_resolution + 1).
constexpr std::size_t kDpSocPoints = 100001;
/// strategy.dp: SOC points x stages x gen-set modes of one solve.
constexpr std::size_t kDpGridPoints = 200000000;
/// strategy.dp: stages x modes x controls of one solve (each keeps its cost and battery powers).
constexpr std::size_t kDpStageControls = 10000000;
/// Diagnostics printed for one command; the rest are counted.
constexpr std::size_t kPrintedDiagnostics = 50;
/// Characters of untrusted file content quoted in one message (see hevsim::excerpt).
constexpr std::size_t kExcerptChars = 24;

}  // namespace hevsim::limits
