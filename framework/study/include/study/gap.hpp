#pragma once
// Gap attribution (`hevsim gap BASE OTHER`): where the fuel of one run differs from another's on the
// same trip, split into named terms that add up to the total. docs/tuning.md#gap-attribution
// gives the equations; in short, for each run (from its time series, any architecture):
//   F        fuel;  F_fired: fuel while the engine is fired but delivers nothing (start, warm-up)
//   E_out    engine output = F - engine loss;  eta = E_out / F over the delivering intervals
//   ledger   F - L_engine = W + sum(other losses) + L_battery + accessories + OBD + S
//            (W: net wheel energy delivered; S: chemical energy stored in the battery)
// and with p = 1 / eta_base and the correction efficiency eta_c (default eta_base):
//   raw difference            dF = dF_c + dS / eta_c          ("energy stored at the end")
//   SOC-corrected difference  dF_c = starts and warm-up (dF_fired - p dE_out,fired)
//                                  + converter efficiency (E_out,deliv,other (1/eta_other - 1/eta_base))
//                                  + p (d losses, each + d OBD + d accessories - d trace miss
//                                       + d friction braking)
//                                  + dS (p - 1/eta_c)  (stored energy valued at another efficiency)
//                                  + residual (round-off and the runs' own ledger residuals)
#include <hevsim/json.hpp>
#include <string>
#include <vector>

namespace hevsim::study {

struct GapOptions {
  /// Fuel-to-stored-energy efficiency for the SOC correction; 0: the base run's average
  /// fuel-converter efficiency.
  double correction_efficiency = 0;
  /// Width of the engine-output bins of the operating-point tables when a run uses more than a
  /// dozen distinct outputs (a run at a few fixed gen-set points gets one row per point).
  double bin_kw = 5.0;
};

/// One named term of the SOC-corrected difference.
struct GapTerm {
  std::string key;    ///< e.g. "converter_efficiency", "loss_battery"
  std::string label;  ///< e.g. "fuel-converter efficiency"
  double fuel_kwh = 0;
};

/// One row of a run's operating-point table: an engine-output point or bin.
struct OperatingPoint {
  std::string label;     ///< "21.5 kW", "20-25 kW", "fired (start, warm-up)", "off"
  double output_kw = 0;  ///< mean engine output while in it
  double time_s = 0, output_kwh = 0, fuel_kwh = 0;
  double efficiency() const { return fuel_kwh > 0 ? output_kwh / fuel_kwh : 0.0; }
};

/// What one run folder holds, summed over its time series.
struct RunTotalsFromSeries {
  std::string dir, name, strategy;
  double fuel_kwh = 0, fired_fuel_kwh = 0, fired_output_kwh = 0, output_kwh = 0, delivering_fuel_kwh = 0,
         delivering_output_kwh = 0;
  double wheel_kwh = 0, trace_miss_kwh = 0, friction_kwh = 0, accessory_kwh = 0, obd_kwh = 0;
  double stored_kwh = 0;  ///< chemical energy stored in the battery over the run (charge +)
  std::vector<std::pair<std::string, double>> losses;  ///< every loss but the engine's, battery last
  double ledger_residual_kwh = 0;
  double soc_initial_pct = 0, soc_final_pct = 0;
  bool battery = false;
  std::size_t starts = 0;  ///< intervals where the engine goes from off to running
  std::vector<OperatingPoint> points;
  /// (engine output kW, efficiency) of the delivering intervals, rounded to 0.1 kW and 0.001 and
  /// each pair once: the efficiency curve the run's points lie on (for the plot).
  std::vector<std::pair<double, double>> curve;
  double converter_efficiency() const {
    return delivering_fuel_kwh > 0 ? delivering_output_kwh / delivering_fuel_kwh : 0.0;
  }
};

struct GapResult {
  RunTotalsFromSeries base, other;
  double correction_efficiency = 0;
  std::string correction_source;  ///< how it was chosen
  double raw_difference_kwh = 0, stored_energy_kwh = 0, soc_corrected_difference_kwh = 0, residual_kwh = 0;
  std::vector<GapTerm> terms;  ///< they and the residual add up to soc_corrected_difference_kwh
  std::vector<std::string> warnings;
};

/// Reads two run folders of the same trip (refused with InputError otherwise: different cycle,
/// vehicle, time step, or requested wheel power) and attributes the difference OTHER - BASE.
GapResult gap(const std::string& base_dir, const std::string& other_dir, const GapOptions& o = {});

/// gap.json.
Json gap_json(const GapResult& g);
/// The printed table.
std::string gap_text(const GapResult& g);

}  // namespace hevsim::study
