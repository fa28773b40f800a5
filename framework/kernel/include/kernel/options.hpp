#pragma once
/// Options that both the command line and the Python API take (--jobs / jobs=, --shard / shard=),
/// defined once: the same values are accepted and refused, with the same message. `name` is the
/// option as the caller spells it ("--jobs" on the command line, "jobs" in Python).
#include <cctype>
#include <cstdlib>
#include <hevsim/diagnostics.hpp>
#include <hevsim/text.hpp>
#include <string>

namespace hevsim::kernel {

/// Cases run at once: 1 to this many threads.
constexpr long long kMaxJobs = 4096;

/// `n` as a count of cases run at once (1 to kMaxJobs; 0 too, meaning every core, where
/// `zero_is_every_core`). Throws InputError naming the option.
inline int checked_jobs(long long n, const std::string& name, bool zero_is_every_core = false) {
  if ((n >= 1 && n <= kMaxJobs) || (zero_is_every_core && n == 0)) return static_cast<int>(n);
  throw InputError(name + ": cases run at once, a whole number from " + (zero_is_every_core ? "0 (every core)" : "1") +
                   " to " + std::to_string(kMaxJobs) + " (got " + std::to_string(n) + ")");
}

/// A shard "K/N": every N-th case of the sorted ids starting at K (0 <= K < N <= kMaxJobs).
struct Shard {
  int k = 0, n = 1;
};

/// `text` as a shard; throws InputError naming the option, with a bounded excerpt of the text.
inline Shard parse_shard(const std::string& text, const std::string& name) {
  const auto whole = [](const std::string& s, long long& v) {
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    v = std::atoll(s.c_str());
    return true;
  };
  const std::size_t slash = text.find('/');
  long long k = -1, n = 0;
  if (slash != std::string::npos && whole(text.substr(0, slash), k) && whole(text.substr(slash + 1), n) && n >= 1 &&
      n <= kMaxJobs && k < n)
    return Shard{static_cast<int>(k), static_cast<int>(n)};
  throw InputError(name + ": K/N, whole numbers with 0 <= K < N <= " + std::to_string(kMaxJobs) + " (got '" +
                   excerpt(text, 40) + "')");
}

}  // namespace hevsim::kernel
