#pragma once
// `hevsim calibrate ...` (tools/hevsim/calibrate_cmd.cpp); the arguments after "calibrate".
#include <string>
#include <vector>

namespace hevsim::cli {
/// Parses its options, runs kernel::calibrate and writes the outputs. Returns the exit code:
/// 0 ok, 1 the fit failed (not identifiable, infeasible), 2 usage or configuration error, 3 plugin error.
int calibrate_command(const std::vector<std::string>& args);
}  // namespace hevsim::cli
