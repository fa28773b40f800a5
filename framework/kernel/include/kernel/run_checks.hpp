#pragma once
// Kernel-private: the checks of a built plant before it runs (hevsim validate, hevsim run, every
// matrix case): the run's size, every plugin's check_plant(), the cycle's plausibility.
#include <cstddef>
#include <hevsim/diagnostics.hpp>
#include <string>
#include <vector>

#include "kernel/export.hpp"
#include "kernel/limits.hpp"
#include "kernel/runner.hpp"

HEVSIM_KERNEL_API_BEGIN
namespace hevsim::kernel {

/// Time-step intervals of a trip of `duration_s` at `dt_s` (floor(duration / dt)); throws
/// RuntimeError beyond limits::kRunIntervals or when not finite. Why here: resample() must never
/// turn a huge or infinite quotient into a size.
std::size_t checked_interval_count(double duration_s, double dt_s);

/// Checks a built plant. Every error (exit 2) at its place in the scenario: a run of more than
/// limits::kRunIntervals steps (at simulation.time_step_s), and the errors plugins' check_plant()
/// report; throws ConfigError with all of them. Returns the warnings (the plugins' and, with
/// `trace_plausibility`, the cycle's: a run reports those with its results), located the same way.
std::vector<Diagnostic> check_plant(const Plant& plant, const Value& resolved, bool trace_plausibility);

/// "file:line:col: warning: key.path: message".
std::string warning_text(const Diagnostic& d);

/// Adds warnings (as {check: "plant_check", message}) to a summary's `warnings`, first, without
/// repeating a message already there.
void add_warnings(RunSummary& summary, const std::vector<Diagnostic>& warnings);

}  // namespace hevsim::kernel
HEVSIM_KERNEL_API_END
