#pragma once
// Kernel-private: scenario matrices (a base scenario x axes of overrides) run as regression suites.
// Format and use: docs/matrix.md.
#include "kernel/registry.hpp"

#include <hevsim/json.hpp>
#include <hevsim/value.hpp>

#include <map>
#include <string>
#include <vector>

namespace hevsim::kernel {

constexpr int kMatrixFormatVersion = 1;

/// One override of a case: `key` is a scenario key path (or the special key `base`, the scenario
/// file); `value` keeps its mark in the matrix file.
struct MatrixOverride {
  std::string key;
  Value value;
  std::string text;  ///< flow-YAML text of the value (what --set would be given)
};

struct MatrixCase {
  std::string id;
  std::vector<MatrixOverride> overrides;  ///< in matrix order (axes order, then the case's own keys)
  Mark mark;                              ///< where the case comes from in the matrix file
  std::string base;                       ///< absolute scenario file of this case
};

struct Tolerance {
  double abs = 0;
  double rel = 0;
};

struct Matrix {
  std::string file;   ///< as given
  std::string base;   ///< absolute default base scenario
  std::vector<MatrixCase> cases;  ///< sorted by id
  std::vector<std::string> metrics;
  Tolerance default_tolerance{0.0, 1e-9};
  std::map<std::string, Tolerance> tolerances;
};

/// Reads and expands a matrix file (axes, zip, exclude, cases). Throws ConfigError with every
/// problem found, each at its place in the matrix file.
Matrix load_matrix(const std::string& file);

/// Flow-YAML text of a value: `2100`, `"5"`, `{type: cycle.csv, file: a.csv}`.
std::string flow_text(const Value& v);

/// The readable id part of one value (sanitized: [A-Za-z0-9._+-]).
std::string slug(const std::string& text);

/// Loads the case's scenario (base + overrides as --set, marks pointing at the matrix file) and
/// validates it. Problems go to `diags`; returns the resolved scenario.
Value resolve_case(const MatrixCase& c, Registry& reg, Diagnostics& diags);

/// Tolerances as recorded in results.json.
Json tolerances_json(const Matrix& m);

/// Within tolerance: |result - baseline| <= max(abs, rel * |baseline|).
bool within(double result, double baseline, const Tolerance& t);

/// `hevsim matrix ...` (args after "matrix"). Returns the exit code (0 ok, 1 failed cases or a
/// regression, 2 configuration/usage error, 3 plugin error); prints its own diagnostics.
int matrix_command(const std::vector<std::string>& args);

}  // namespace hevsim::kernel
