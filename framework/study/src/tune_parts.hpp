#pragma once
// Private to the study library: the pieces of `hevsim tune` (tune_eval.cpp: running cases and the
// journal; tune.cpp: the optimiser and the outputs).
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "study/tune.hpp"

namespace hevsim::study::detail {

/// One case's metrics of one run.
struct CaseRun {
  bool ok = false;
  std::string error;
  double objective = std::nan("");
  std::vector<double> constraint;  ///< the metric of each constraint (NaN where the summary lacks it)
  std::vector<double> report;      ///< each of the spec's report metrics (NaN where absent)
};

/// Runs the cases of a case set with given parameter values (key=value assignments), `jobs` at a
/// time. Each worker keeps its own prepared scenario per case (built once, then reconfigured), so
/// a candidate costs its runs only.
class Evaluator {
 public:
  /// `strategy`: the strategy section every case runs with instead of its own (the reference).
  Evaluator(kernel::Session& session, const TuneSpec& spec, const matrix::Matrix& cases, unsigned jobs, bool allow,
            const Value* strategy = nullptr);
  ~Evaluator();
  std::vector<CaseRun> run(const std::vector<std::string>& sets);
  std::size_t size() const { return resolved_.size(); }
  const std::vector<std::string>& ids() const { return ids_; }
  std::size_t runs() const { return runs_; }
  /// The metric paths every summary of the first case holds, for "did you mean".
  std::vector<std::string> metric_paths() const { return paths_; }

 private:
  CaseRun run_one(unsigned worker, std::size_t c, const std::vector<std::string>& sets);
  kernel::Session& s_;
  const TuneSpec& spec_;
  std::vector<Value> resolved_;
  std::vector<std::string> ids_, bases_;
  unsigned jobs_;
  std::vector<std::vector<std::unique_ptr<kernel::Prepared>>> prepared_;  // [worker][case]
  std::vector<std::string> paths_;
  std::size_t runs_ = 0;
};

/// One evaluation of the objective (a point of the unit cube and what it gave).
struct Evaluation {
  std::vector<double> u;      ///< in [0, 1]^n, the optimiser's coordinates
  std::vector<double> x;      ///< the parameter values
  std::string phase;          ///< global, local
  double objective = 0;       ///< the reduced metric over the training cases (NaN: a case failed)
  double violation = 0;       ///< sum over the constraints of their largest violation over the cases
  std::vector<double> slack;  ///< per constraint: the largest (bound - value) or (value - bound), <= 0 holds
  double penalized = 0;       ///< objective + penalty * violation (what the global pass minimises)
  bool feasible = false;
  std::string error;
  std::vector<double> case_objective;
};

/// The journal of a tune (OUT/journal.jsonl): a header line, then one line per evaluation, each
/// appended and flushed as it is made; --resume replays it.
class Journal {
 public:
  /// Reads an existing journal (limits::kResultsFileBytes; a partial last line is dropped) and
  /// checks that it belongs to `key`; then appends to it. Throws InputError.
  Journal(const std::string& file, const std::string& key, std::size_t parameters, std::size_t constraints,
          bool resume);
  ~Journal();
  const std::vector<Evaluation>& recorded() const { return recorded_; }
  void append(const Evaluation& e);

 private:
  std::string file_;
  std::vector<Evaluation> recorded_;
  std::FILE* f_ = nullptr;
};

Json evaluation_json(const Evaluation& e);
/// The value of parameter p at unit coordinate u (linear or log, rounded when integer).
double to_value(const TuneParameter& p, double u);
/// The unit coordinate of value x.
double to_unit(const TuneParameter& p, double x);

}  // namespace hevsim::study::detail
