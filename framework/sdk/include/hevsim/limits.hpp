#pragma once
/// The sizes plugins check in what they read (data files, traces), before anything of that size is
/// allocated. Each limit is stated in the error that refuses an input beyond it, and listed in
/// docs/reliability.md with the kernel's (kernel/limits.hpp), the matrix library's
/// (matrix/limits.hpp) and strategy.dp's (plugins/dp/dp_limits.hpp).
#include <cstddef>

namespace hevsim::limits {

// Why these values: each is 10-1000 times what the shipped scenarios, data and matrices need,
// and small enough that an input at the limit costs seconds and at most a few hundred MB.

/// Data files plugins read (cycle traces, maps, test logs, tables).
constexpr std::size_t kDataFileBytes = 64u << 20;  // 64 MiB
/// Problems reported per data file before the reader stops.
constexpr std::size_t kDataFileDiagnostics = 10;
/// Samples of one cycle trace as a plugin builds it (composites: segments x laps).
constexpr std::size_t kTraceSamples = 2000000;
/// Characters of untrusted file content quoted in one message (see hevsim::excerpt).
constexpr std::size_t kExcerptChars = 24;

}  // namespace hevsim::limits
