#pragma once
// Kernel-private: scenario matrices (a base scenario x axes of overrides) run as regression suites.
// Format and use: docs/matrix.md. The sources: matrix.cpp (reading a matrix file),
// matrix_cases.cpp (its cases and ids), matrix_run.cpp (validating, running, resuming),
// matrix_results.cpp (results files: writing, reading, compare, merge). The command line is
// tools/hevsim/matrix_cli.cpp.
#include <hevsim/json.hpp>
#include <hevsim/value.hpp>
#include <map>
#include <string>
#include <vector>

#include "kernel/registry.hpp"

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
  std::string file;               ///< as given
  std::string base;               ///< absolute default base scenario
  std::vector<MatrixCase> cases;  ///< sorted by id
  std::vector<std::string> metrics;
  std::vector<Mark> metric_marks;  ///< where each metric is listed
  Tolerance default_tolerance{0.0, 1e-9};
  std::map<std::string, Tolerance> tolerances;
};

// --- reading and expanding (matrix.cpp, matrix_cases.cpp) ---

/// Reads and expands a matrix file (axes, zip, exclude, cases). Throws ConfigError with every
/// problem found, each at its place in the matrix file.
Matrix load_matrix(const std::string& file);

/// Flow-YAML text of a value: `2100`, `"5"`, `{type: cycle.csv, file: a.csv}`.
std::string flow_text(const Value& v);

/// The readable id part of one value (sanitized: [A-Za-z0-9._+-]).
std::string slug(const std::string& text);

/// A case id: letters, digits and . _ - +, starting with a letter or digit, at most 200
/// characters (so it is a plain folder name). Ids read from files are held to the same rule.
bool valid_case_id(const std::string& id);

/// Loads the case's scenario (base + overrides as --set, marks pointing at the matrix file) and
/// validates it. Problems go to `diags`; returns the resolved scenario.
Value resolve_case(const MatrixCase& c, Registry& reg, Diagnostics& diags);

/// Tolerances as recorded in results.json.
Json tolerances_json(const Matrix& m);

/// Within tolerance: |result - baseline| <= max(abs, rel * |baseline|).
bool within(double result, double baseline, const Tolerance& t);

// --- validating and running (matrix_run.cpp) ---

/// Validates every case (all problems at once, a problem common to many cases once). Throws
/// ConfigError; returns the resolved scenarios in case order.
std::vector<Value> validate_cases(const Matrix& m, Registry& reg);

struct MatrixRunOptions {
  std::string matrix, out;
  int jobs = 1;
  bool resume = false, quiet = false;
  int shard_k = 0, shard_n = 1;
  bool sharded = false;
};

/// `hevsim matrix run`: validates, checks the metrics on a first case, runs the rest on a pool,
/// writes DIR/cases/<id>/ and DIR/results.{csv,json}. Returns 0, or 1 when a case failed.
/// Throws ConfigError / std::invalid_argument (exit 2) and PluginError (exit 3).
int run_matrix(const MatrixRunOptions& o);

/// `hevsim matrix list|validate`: prints the case ids and overrides (validating them first).
int list_matrix(const std::string& file, bool validate);

// --- results files (matrix_results.cpp) ---

Json overrides_json(const MatrixCase& c);
/// One results row (order of keys fixed: compare and merge rely on nothing else).
Json make_row(const MatrixCase& c, const std::vector<std::string>& metrics);
/// Fills the row's metrics (and warnings) from a summary; "" or the error for a missing metric.
std::string fill_metrics(Json& row, const Json& summary, const std::vector<std::string>& metrics);
Json results_json(const Matrix& m, const std::vector<Json>& rows, const std::string& shard, double wall, double run);
/// A results file's `counts`: cases, ok, failed and with_warnings of these rows.
Json case_counts(const std::vector<Json>& rows);
std::string results_csv(const std::vector<std::string>& metrics, const std::vector<Json>& rows);
void write_results(const std::string& dir, const Json& results);
/// A results.json (or a folder holding one), read within limits::kResultsFileBytes and
/// limits::kJsonDepth and validated field by field; throws std::invalid_argument naming the file
/// and what is missing or wrong.
Json read_results(const std::string& path);
/// Any JSON file hevsim wrote (case.json, summary.json), within the same limits; throws
/// std::invalid_argument.
Json read_json_file(const std::string& file, const std::string& what);
/// Without timing: what a baseline keeps.
Json strip_timing(const Json& results);
/// `hevsim matrix compare`: 0, or 1 on a regression; throws std::invalid_argument (exit 2).
int compare_results(const std::string& results, const std::string& baseline, bool update);
/// `hevsim matrix merge`: 0, 1 when incomplete or a case failed; throws std::invalid_argument.
int merge_results(const std::string& out, const std::vector<std::string>& dirs);

}  // namespace hevsim::kernel
