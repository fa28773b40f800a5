#pragma once
// The arithmetic of report.sae_j1711 (SAE J1711 CD/CS energy consumption, SAE J2841 utility
// factor), kept apart from the plugin glue so that tests can feed it hand-built trips, including a
// separate charge-sustaining test run that the kernel does not run yet. Plugin-internal: not part
// of the SDK. Definitions, sources and what is unverified: docs/battery_strategy_ec.md.
//
// Per interval k of length dt: distance d_k = speed_mps[k] dt; fuel energy fuel_kw[k] dt; terminal
// (DC) battery energy out battery_kw[k] dt; chemical battery energy out
// (battery_kw[k] + battery_loss_kw[k]) dt = V_oc I dt (eq. 8: = -dSOC/100 C_batt). The net energy
// change of the battery is NEC = -(chemical energy out).
#include <cstddef>
#include <hevsim/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace hevsim::j1711 {

constexpr double kKmPerMile = 1.609344;

/// SAE J2841 curve: UF(d) = 1 - exp(-sum_i c_i x^i), x = min(d / ND, 2), d in miles.
struct UfCurve {
  const char* name;
  double nd_mi;
  std::vector<double> c;
};
/// "fuf" (fleet UF, ND 399 mi) or "mdiuf" (multi-day individual UF, ND 400 mi).
const UfCurve& uf_curve(const std::string& name);
double utility_factor(const UfCurve& u, double miles);

/// One run's channels per interval (pointers into its time series, each of length n).
struct TripView {
  std::size_t n = 0;
  double dt_s = 1;
  const double* speed_mps = nullptr;
  const double* mode_cs = nullptr;
  const double* fuel_kw = nullptr;
  const double* battery_kw = nullptr;
  const double* battery_loss_kw = nullptr;
  const double* soc_pct = nullptr;         ///< after each interval
  const double* genset_elec_kw = nullptr;  ///< may be null (architectures without the column)
  const double* wheel_power_kw = nullptr;  ///< may be null: NEC basis of cycles without fuel
  double initial_soc_pct = 0;
  /// Test cycles: consecutive interval ranges [first, end) covering [0, n).
  struct Cycle {
    std::string label;
    std::size_t first = 0, end = 0;
  };
  std::vector<Cycle> cycles;
};

/// Cycles from labelled first samples (CycleTrace::parts) of a trace with n intervals. Without
/// parts the whole trip is one cycle; intervals before the first part form a cycle of their own.
std::vector<TripView::Cycle> cycles_from_parts(const std::vector<std::pair<std::string, std::size_t>>& parts,
                                               std::size_t n);

struct Settings {
  double charger_efficiency = 0.83;
  std::string uf_curve = "fuf";
  double soc_correction_efficiency = 0;  ///< 0: the run's sum genset_elec_kw / sum fuel_kw
  double cd_end_nec_pct = 1;             ///< |NEC| <= this % of the cycle's basis energy: CS cycle
  double cs_nec_tolerance_pct = 1;       ///< |NEC| of the CS test <= this % of its fuel energy
};

/// The keys both methods fill; the report copies the chosen method's values to its top level.
const std::vector<std::string>& headline_keys();

/// sum genset_elec_kw / sum fuel_kw over the intervals with fuel; < 0 when not available.
double genset_average_efficiency(const TripView& t);

/// The paper's reading of eq. (17): CD and CS split by the strategy's mode_cs, one UF at the CD
/// distance.
Json paper_trip_level(const TripView& trip, const Settings& s);

/// SAE J1711 cycle by cycle: CD cycles (transition included) weighted by UF_i = UF(D_i) -
/// UF(D_{i-1}); the CS test (the trip's own CS cycles, or `cs_test` when given: a separate run, all
/// of it) SOC-corrected and weighted by 1 - UF(D_n).
Json cycle_by_cycle(const TripView& trip, const TripView* cs_test, const Settings& s);

}  // namespace hevsim::j1711
