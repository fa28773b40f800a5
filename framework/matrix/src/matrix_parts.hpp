#pragma once
// Kernel-private, shared by the matrix sources: a matrix file as read (matrix.cpp) before its
// cases are built (matrix_cases.cpp). Everything else uses matrix/matrix.hpp.
#include <filesystem>
#include <hevsim/diagnostics.hpp>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "kernel/output.hpp"
#include "kernel/recording.hpp"
#include "kernel/run_folder.hpp"
#include "kernel/runner.hpp"
#include "matrix/limits.hpp"
#include "matrix/matrix.hpp"

namespace hevsim::matrix {

using namespace kernel;  // the kernel's run API (a private header or a source file only)

struct MatrixAxis {
  std::string key;
  Mark key_mark;
  std::vector<Value> values;
  std::vector<std::string> texts;  ///< flow_yaml() of each value
  int dim = -1;                    ///< the dimension (zip group) the axis moves with
};

/// One `exclude:` rule: (axis index, value text) pairs that must all match.
struct MatrixRule {
  std::vector<std::pair<int, std::string>> match;
  Mark mark;
};

struct MatrixFile {
  std::string file;  ///< as given
  std::string dir;   ///< absolute folder of the file (overrides' relative paths start there)
  Value root;
  std::string base;  ///< absolute default base scenario ("" when the file names none)
  std::vector<MatrixAxis> axes;
  std::vector<std::vector<int>> dims;  ///< axis indexes moving together: zip groups, then single axes
  std::vector<int> dim_order;          ///< dimensions in the order of their first axis in the file
  std::vector<MatrixRule> rules;
  std::vector<std::string> metrics;
  std::vector<Mark> metric_marks;
  Tolerance default_tolerance{0.0, 1e-9};
  std::map<std::string, Tolerance> tolerances;
};

/// Reads the file's keys (version, base, axes, zip, exclude, metrics, tolerances); problems go to
/// `d`. Throws ConfigError only when the file cannot be read as a YAML map.
MatrixFile read_matrix_file(const std::string& file, Diagnostics& d);

/// The cases of a matrix: the axes' product (zip groups together, exclusions dropped), then the
/// explicit `cases:`, each with its id; sorted by id. Sizes are checked before the expansion
/// (limits::kMatrixCases).
std::vector<MatrixCase> build_cases(const MatrixFile& mf, Diagnostics& d);

/// What a case's results depend on: its resolved scenario (extended files merged in) and the
/// content of every data file it names. Recorded in case.json; --resume reruns on a change.
std::string input_hash(const Value& resolved, const Registry& reg);

/// The outputs of one case before its folder is committed: the run folder the session wrote (on
/// disk, or in memory for the probe case that ran before any folder existed), and its summary.
struct CaseOutput {
  std::unique_ptr<RunFolder> folder;
  Json summary;
  double seconds = 0;
};

/// Completes the case folder (case.json records the inputs' hash and each file's size and hash,
/// so --resume can tell a whole folder from a damaged or stale one) and commits it.
void write_case(const std::filesystem::path& dir, const MatrixCase& c, CaseOutput& o, const std::string& in_hash);

/// A case folder --resume may keep: a hevsim output of this case, with these inputs, every file
/// whole. Returns its summary (and the recorded seconds).
std::optional<Json> complete_case(const std::filesystem::path& dir, const MatrixCase& c, const std::string& in_hash,
                                  double& seconds);

}  // namespace hevsim::matrix
