#pragma once
// Kernel-private: fitting a model's fuel to measured fuel-flow logs (`hevsim calibrate --fuel`,
// docs/calibration.md#fuel). A calibration set file names the model scenario, the parameters to
// fit (scenario key paths with bounds) and the tests (a log each: time, speed and fuel-flow columns
// with their units); every test or part of one belongs to the calibration set or the validation
// set. The fit is a bounded non-linear least squares (NLopt) on the calibration set; the validation
// set is only reported.
#include <hevsim/json.hpp>
#include <hevsim/value.hpp>
#include <string>
#include <vector>

#include "kernel/registry.hpp"
#include "kernel/session.hpp"

namespace hevsim::kernel {

/// A parameter to fit: a numeric key of the model scenario and its bounds.
struct FuelFitKey {
  std::string key;
  double lower = 0, upper = 0;
};

/// A part of a test's log (the whole log by default) and the set it belongs to.
struct FuelSegment {
  std::string name;
  double from_s = -1e300, to_s = 1e300;
  bool validation = false;
};

/// One test: its log file and how to read it, its own scenario overrides, its segments.
struct FuelTest {
  std::string name, log, time_column, speed_column, speed_unit, fuel_column, fuel_unit, sample_meaning;
  double density_kg_per_l = 0, lhv_mj_per_kg = 0;  ///< lhv 0: the model engine's
  std::vector<std::string> sets;                   ///< key.path=value, applied to the model for this test
  std::vector<FuelSegment> segments;
};

/// A calibration set (the file, or built in code).
struct FuelCalibrationSet {
  std::string file, model;
  std::string objective = "cumulative";  ///< cumulative, per_interval or total
  int max_evaluations = 400;
  std::vector<FuelFitKey> fit;
  std::vector<FuelTest> tests;
};

/// Reads and validates a calibration set file (errors at file:line:col, ConfigError).
FuelCalibrationSet read_fuel_set(const std::string& file, const Registry& reg);

struct FuelCalibrationRequest {
  FuelCalibrationSet set;
  std::vector<std::string> model_sets;  ///< --set overrides for the model (every test)
  std::vector<std::string> fit_keys;    ///< --fit: a subset of set.fit by key ("": all)
  std::vector<std::string> hold_out;    ///< --hold-out: tests or segments for validation (overrides `use`)
  bool allow_scenario_code = false;     ///< the opt-in for code the model names (kernel::ResolveOptions)
};

/// What one segment measured and what the model gave before and after the fit (fuel energy, LHV).
struct FuelSegmentResult {
  std::string test, name;
  bool validation = false;
  double from_s = 0, to_s = 0, measured_kwh = 0, before_kwh = 0, after_kwh = 0, lhv_mj_per_kg = 0;
  std::size_t intervals = 0;
};

struct FuelFitParameter {
  std::string key;
  double before = 0, value = 0, lower = 0, upper = 0;
  bool at_bound = false;
};

/// Per test: time, measured and modelled fuel power (kW) per interval, for plots.
struct FuelTrace {
  std::string test;
  std::vector<double> time_s, measured_kw, before_kw, after_kw;
};

struct FuelCalibrationResult {
  std::string set_file, model_file, objective, algorithm;
  std::vector<FuelFitParameter> params;
  std::vector<FuelSegmentResult> segments;
  std::vector<FuelTrace> traces;
  double rms_before = 0, rms_after = 0;  ///< objective residual RMS over the calibration set
  std::size_t residuals = 0, evaluations = 0;
  std::vector<std::vector<double>> correlation;  ///< of the fitted parameters (NaN where undefined)
  std::vector<std::string> warnings, notes;
  Value calibrated;  ///< the model scenario (resolved) with the fitted values
};

/// Runs the fit. Throws ConfigError (bad set or scenario), std::invalid_argument (bad request),
/// CalibrationError (nothing to fit, no calibration segment, fitted values rejected).
FuelCalibrationResult calibrate_fuel(const FuelCalibrationRequest& req, Session& session);

/// Outputs: the fragment with the fitted keys (header: values, errors, warnings), the per-test
/// table (calibration and validation set apart), fit.json, and a trace CSV per test.
std::string fuel_fragment_yaml(const FuelCalibrationResult& r);
std::string fuel_table_text(const FuelCalibrationResult& r);
Json fuel_result_json(const FuelCalibrationResult& r);
std::string fuel_trace_csv(const FuelTrace& t);

}  // namespace hevsim::kernel
