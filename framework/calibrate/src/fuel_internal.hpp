#pragma once
// Shared by the fuel calibration's files (calibrate-internal): a test ready to run, its model runs
// and residuals (fuel_fit.cpp), the optimiser.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "calibrate/fuel.hpp"

namespace hevsim::kernel::fuel_detail {

/// One test: the resolved model on its log (prepared once in the session, then reconfigured for
/// each point the fit tries), the measured fuel per interval, its segments.
struct TestModel {
  const FuelTest* test = nullptr;
  Value resolved;
  std::shared_ptr<kernel::Prepared> run;
  std::vector<double> time_s;       ///< the model's samples (intervals lie between them)
  std::vector<double> measured_kw;  ///< per interval, LHV basis
  double lhv = 0;                   ///< MJ/kg used for the log
  struct Seg {
    std::string name;
    bool validation = false;
    std::vector<std::size_t> k;  ///< the segment's intervals
    double energy_kj = 0;        ///< measured fuel over them
  };
  std::vector<Seg> segs;
};

/// The numeric scalar at a dotted key path of a resolved tree, nullptr when there is none.
Value* number_at(Value& root, const std::string& key);
void set_number(Value& root, const std::string& key, double v);

/// The model on the test's log (its cycle, its overrides), validated; reads the log's fuel.
TestModel prepare(const FuelTest& t, const Value& model_root, const FuelCalibrationSet& set, Session& session,
                  bool allow_scenario_code);
/// The model's fuel power per interval with the keys at `x`; with `warnings`, the run's own
/// plausibility warnings (trace miss, energy balance, ...) are appended to it.
std::vector<double> run_fuel(const TestModel& p, const std::vector<FuelFitKey>& keys, const std::vector<double>& x,
                             Session& session, std::vector<std::string>* warnings = nullptr);
/// Fuel energy over a segment, kJ.
double segment_kj(const TestModel& p, const TestModel::Seg& s, const std::vector<double>& kw);
/// The objective's residuals of the calibration segments of one test.
void append_residuals(const TestModel& p, const std::vector<double>& model_kw, const std::string& objective,
                      std::vector<double>& r);
/// Bounded derivative-free minimum of f over [0, 1]^n from u; names the algorithm used.
std::vector<double> minimise(const std::function<double(const std::vector<double>&)>& f, std::vector<double> u,
                             int max_evaluations, std::string& algorithm);

}  // namespace hevsim::kernel::fuel_detail
