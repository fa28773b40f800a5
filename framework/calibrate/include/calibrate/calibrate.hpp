#pragma once
// Kernel-private: fitting model parameters to a test log (`hevsim calibrate`, docs/calibration.md).
// No Eigen here: the linear algebra lives in calibrate_fit.cpp only (compile time, STYLE.md).
#include <functional>
#include <hevsim/diagnostics.hpp>
#include <hevsim/json.hpp>
#include <hevsim/value.hpp>
#include <string>
#include <vector>

#include "kernel/session.hpp"

namespace hevsim::kernel {

/// The data cannot give the requested fit (a parameter not identifiable, no physical solution,
/// too few samples, fitted values the plugin rejects). `hevsim calibrate` exits 1 with its text.
class CalibrationError : public RuntimeError {
 public:
  using RuntimeError::RuntimeError;
};

// ---- Linear least squares with lower bounds (calibrate_fit.cpp) --------------------------------

/// y ~ X x, X given by columns (one per parameter), x_j >= lower_j.
struct LinearDesign {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::vector<double> y;
  std::vector<double> lower;
};

struct LinearFit {
  std::vector<double> x;
  std::vector<double> standard_error;  ///< NaN where x_j sits at its bound
  std::vector<bool> at_bound;
  double rss = 0;       ///< residual sum of squares
  std::size_t dof = 0;  ///< samples - free parameters
};

/// Groups of parameters the design cannot tell apart (zero columns, or columns linearly
/// dependent to within 1e-9 of the largest singular value of the column-normalised X). Each
/// group lists parameter indices; empty when X has full column rank.
std::vector<std::vector<std::size_t>> unidentifiable(const LinearDesign& d);

/// min ||X x - y||^2 subject to x >= lower: Lawson-Hanson active-set NNLS on z = x - lower
/// (columns scaled to unit norm). Standard errors from sigma^2 (X_F^T X_F)^-1 over the free set F,
/// sigma^2 = rss / dof. Needs dof >= 1.
LinearFit bounded_least_squares(const LinearDesign& d);

/// One bounded parameter fitted by Gauss-Newton on a non-linear model, lo <= s <= hi.
struct ScalarFit {
  double value = 0, standard_error = 0, rss = 0;
  bool at_bound = false;
  int iterations = 0;
};
/// model(s) gives the predictions for parameter s; `y` the observations.
ScalarFit fit_scalar(const std::function<std::vector<double>(double)>& model, const std::vector<double>& y,
                     double start, double lo, double hi);

/// Correlations of the parameters of a least-squares fit from its Jacobian (one column per
/// parameter): (J^T J)^-1 scaled to a unit diagonal. A zero column gets NaN in its row and column;
/// a singular J^T J gives NaN everywhere.
std::vector<std::vector<double>> parameter_correlation(const std::vector<std::vector<double>>& jacobian_columns);

// ---- Road load -----------------------------------------------------------------------------

/// One interval of a log: mean speed, acceleration, grade and wheel power (power method) or
/// nothing but the motion (coast-down: no tractive force).
struct RoadLoadSample {
  double speed_mps = 0, accel_mps2 = 0, grade_rad = 0, power_w = 0;
};

/// The road load being fitted, in SI: F = i m a + m g sin(alpha) + A [v > 0] + B v + C v^2.
struct RoadLoadValues {
  double mass_kg = 0, rotating_inertia_factor = 1, air_density_kg_m3 = 1.2, gravity_m_s2 = 9.81;
  double a_n = 0, b_n_per_mps = 0, c_n_per_mps2 = 0;
  bool cd_a_crr_form = true;  ///< false: the scenario gives coefficients
  double cd_a_m2 = 0, crr = 0;
};

struct FittedParameter {
  std::string name, unit;
  double before = 0, value = 0, standard_error = 0, lower = 0, upper = 0;
  bool at_bound = false;
};

struct FitReport {
  std::string method;  ///< wheel_power, coastdown, motor_electrical or bus
  std::vector<FittedParameter> params;
  std::size_t samples = 0, dof = 0;
  double rms_before = 0, rms_after = 0;
  std::string residual_unit;  ///< kW (power methods) or N (coast-down)
  std::vector<std::string> notes;
  /// Results that are probably wrong although the fit ran (printed, and in fit.json): a log whose
  /// level is implausible against the model, a parameter at its bound, a fit that barely helped.
  std::vector<std::string> warnings;
};

/// The parameters the road-load fit knows, with their units.
const std::vector<std::pair<std::string, std::string>>& road_load_parameters();

/// Fits `names` (a subset of road_load_parameters()) to the samples with v > min_speed_mps,
/// holding the others at `model`'s values. Power method: P = v F; coast-down: 0 = F.
/// Throws CalibrationError when a parameter is not identifiable or no physical fit exists, and
/// std::invalid_argument for a request that mixes the A/B/C and CdA/Crr forms.
FitReport fit_road_load(const std::vector<RoadLoadSample>& samples, const RoadLoadValues& model,
                        const std::vector<std::string>& names, bool coastdown, double min_speed_mps);

// ---- The command as a library call ---------------------------------------------------------

struct CalibrationRequest {
  std::string model_file;            ///< scenario with vehicle.road_load (and a motor for motor fits)
  std::string log_file;              ///< scenario whose vehicle is vehicle.measured ("" with coastdown)
  std::vector<std::string> sets;     ///< --set overrides for the model
  std::vector<std::string> fit;      ///< parameter names or presets: abc, physical, motor_efficiency_scale
  bool coastdown = false;            ///< the model's cycle is a coast-down speed log (no tractive force)
  double min_speed_mps = 1.0;        ///< slower intervals are left out (F = P / v is ill-defined near 0)
  bool allow_scenario_code = false;  ///< the opt-in for code the scenarios name (kernel::ResolveOptions)
};

struct CalibrationResult {
  FitReport fit;
  std::string model_file, log_file, section_key;  ///< section_key: "vehicle" or "motor"
  Value calibrated;                               ///< the resolved model scenario with the fitted values
  Json before, after, measured;                   ///< Table 2 metrics (cycle_analysis) of each
  Json vehicle_after;                             ///< the calibrated vehicle's summary() (equivalents)
  std::string table_quantity;                     ///< "wheel power" or "motor electrical power"
};

/// Loads, fits, validates the calibrated scenario and computes the before/after comparison.
/// Throws ConfigError (bad scenario), std::invalid_argument (bad request), CalibrationError.
CalibrationResult calibrate(const CalibrationRequest& req, Session& session);

/// The checks of a finished road-load or motor fit that become warnings (FitReport::warnings): a
/// log whose positive energy is more than twice or under half the model's (a unit or column
/// mistake), a parameter at its bound, a fit that lowered the residual RMS by less than 10 %.
void add_fit_warnings(CalibrationResult& r);

/// The scenario fragment: the fitted section with its values; standard errors and residual RMS
/// in the header comment.
std::string fragment_yaml(const CalibrationResult& r);
/// One row of the paper's Table 2: a key of the summary's cycle_analysis section, its label and unit.
struct CycleTableRow {
  const char* key;
  const char* label;
  const char* unit;
};
/// The rows of Table 2, in the paper's order: `hevsim compare-cycle` and table2_text() print these.
const std::vector<CycleTableRow>& cycle_table_rows();
/// Before / after / measured Table 2 rows (the compare-cycle rows).
std::string table2_text(const CalibrationResult& r);
Json result_json(const CalibrationResult& r);

}  // namespace hevsim::kernel
