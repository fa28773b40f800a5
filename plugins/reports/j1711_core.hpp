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

/// A test cycle: consecutive intervals [first, end).
struct Cycle {
  std::string label;
  std::size_t first = 0, end = 0;
};

/// One run's channels per interval (arrays of length n): how tests hand a trip over. The report
/// itself never holds these; it gathers TripSums interval by interval (TripAccumulator).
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
  /// Test cycles, covering [0, n).
  using Cycle = j1711::Cycle;
  std::vector<Cycle> cycles;
};

/// Cycles from labelled first samples (CycleTrace::parts) of a trace with n intervals. Without
/// parts the whole trip is one cycle; intervals before the first part form a cycle of their own.
std::vector<Cycle> cycles_from_parts(const std::vector<std::pair<std::string, std::size_t>>& parts, std::size_t n);

constexpr std::size_t kJudge = static_cast<std::size_t>(-1);

/// What procedure.sae_j1711 tells report.sae_j1711 (the same library): its runs' phases, and the keys
/// of its summary section holding the end of the CD test it found.
constexpr const char* kPhaseCd = "cd";
constexpr const char* kPhaseCs = "cs";
constexpr const char* kCdEndKey = "cd_end_nec_pct";          ///< the criterion it judged with
constexpr const char* kFirstCsKey = "first_cs_cycle_index";  ///< 0-based CD-test run meeting it, or null

struct Settings {
  /// False for a vehicle without a charger (Powertrain::charger_kw() == 0): every interval is
  /// charge sustaining, whatever the strategy's mode flag says, and no cycle is CD.
  bool plug_in = true;
  /// The first charge-sustaining cycle when a procedure has judged it (kJudge: by cd_end_nec_pct).
  std::size_t first_cs_cycle = kJudge;
  double charger_efficiency = 0.83;
  std::string uf_curve = "fuf";
  double soc_correction_efficiency = 0;  ///< 0: the run's sum genset_elec_kw / sum fuel_kw
  double cd_end_nec_pct = 1;             ///< |NEC| <= this % of the cycle's basis energy: CS cycle
  double cs_nec_tolerance_pct = 1;       ///< |NEC| of the CS test <= this % of its fuel energy
};

/// Energy sums over a stretch of intervals.
struct Sums {
  double m = 0, fuel_kwh = 0, dc_kwh = 0, chem_kwh = 0, wheel_pos_kwh = 0;
  bool any_cs = false;
  double km() const { return m / 1000.0; }
};

/// a += b (every sum; any_cs or-ed).
void add(Sums& a, const Sums& b);

/// Everything both methods need of a run: sums per test cycle, per CD/CS mode, over the CS test
/// (the cycles from the first charge-sustaining one on) and over the whole run. Its size grows
/// with the number of cycles, not of intervals.
struct TripSums {
  std::size_t n = 0;
  double initial_soc_pct = 0;  ///< SOC before interval 0 (the caller sets it)
  bool has_genset = false;     ///< the run has a genset_elec_kw column
  std::vector<Cycle> cycles;
  std::vector<Sums> cycle;  ///< per cycle
  Sums cd, cs;              ///< by the strategy's mode_cs
  Sums all;
  /// cycle_by_cycle: the first cycle meeting the charge-sustaining criterion (cycles.size(): none)
  /// and the sums from its first interval to the end.
  std::size_t first_cs_cycle = 0;
  Sums cs_test;
  long first_cs = -1;                    ///< the first interval with mode_cs != 0 (-1: none)
  double soc_before_cs = 0;              ///< SOC after interval first_cs - 1 (when first_cs > 0)
  double final_soc_pct = 0;              ///< SOC after the last interval
  double gen_kwh = 0, gen_fuel_kwh = 0;  ///< over the intervals with fuel: gen-set output, fuel
};

/// Gathers TripSums one interval at a time, in order.
class TripAccumulator {
 public:
  struct Interval {
    double speed_mps = 0, mode_cs = 0, fuel_kw = 0, battery_kw = 0, battery_loss_kw = 0, soc_pct = 0;
    double genset_elec_kw = 0, wheel_power_kw = 0;
  };
  TripAccumulator(std::vector<Cycle> cycles, double dt_s, bool has_genset, const Settings& s);
  void add(const Interval& x);
  /// After the last interval.
  TripSums finish(double initial_soc_pct);

 private:
  TripSums t_;
  double dt_, h_, cd_end_pct_;
  bool plug_in_ = true;
  std::size_t k_ = 0, c_ = 0;
};

/// A TripView's sums (the view's cycles; Settings for the end-of-CD criterion).
TripSums summarize(const TripView& t, const Settings& s);

/// J1711's end of the CD test: |NEC| <= `pct` % of the cycle's fuel energy (of its positive
/// tractive energy when it burns none). NEC = -chemical energy out; false with no basis.
bool charge_sustaining_cycle(double chem_out_kwh, double fuel_kwh, double wheel_pos_kwh, double pct);

/// A CS test's net energy change as a percentage of its fuel energy, -100 chem_out / fuel
/// (SAE J1711-2010); `fuel_kwh` must be > 0.
double cs_nec_pct(double chem_out_kwh, double fuel_kwh);
/// A CS test counts only charge balanced: it burns fuel and |NEC| <= `tolerance_pct` % of it.
bool cs_charge_balanced(double chem_out_kwh, double fuel_kwh, double tolerance_pct);

/// A run of a vehicle without a charger: every interval charge sustaining (the strategy's CD
/// intervals moved to CS), the whole trip the CS test, no CD cycle.
void as_charge_sustaining(TripSums& t);

/// Several runs as one trip, each run one test cycle (a procedure's CD test): the runs' sums in
/// order; the first CS cycle from `s.first_cs_cycle` (or judged).
TripSums concatenate(const std::vector<TripSums>& runs, const std::vector<std::string>& labels, const Settings& s);

/// A charge-sustaining hybrid's test (SAE J1711 HEV test, J1711-2010's rule): |NEC| within
/// cs_nec_tolerance_pct of the fuel energy: the fuel as it is; outside it: no figure (status
/// not_charge_balanced). Fuel economy in Wh/km, and L/100 km and mpg with the fuel's heating value
/// and density (null where unknown).
Json hev_cs_test(const TripSums& t, const Settings& s, double lhv_mj_per_kg, double density_kg_per_l);

/// The keys both methods fill; the report copies the chosen method's values to its top level.
const std::vector<std::string>& headline_keys();

/// sum genset_elec_kw / sum fuel_kw over the intervals with fuel; < 0 when not available.
double genset_average_efficiency(const TripSums& t);

/// The paper's reading of eq. (17): CD and CS split by the strategy's mode_cs, one UF at the CD
/// distance.
Json paper_trip_level(const TripSums& trip, const Settings& s);

/// SAE J1711 cycle by cycle: CD cycles (transition included) weighted by UF_i = UF(D_i) -
/// UF(D_{i-1}); the CS test (the trip's own CS cycles, or `cs_test` when given: a separate run, all
/// of it) SOC-corrected and weighted by 1 - UF(D_n).
Json cycle_by_cycle(const TripSums& trip, const TripSums* cs_test, const Settings& s);

/// The same from views (tests).
inline Json paper_trip_level(const TripView& trip, const Settings& s) {
  return paper_trip_level(summarize(trip, s), s);
}
inline Json cycle_by_cycle(const TripView& trip, const TripView* cs_test, const Settings& s) {
  if (!cs_test) return cycle_by_cycle(summarize(trip, s), nullptr, s);
  const TripSums cs = summarize(*cs_test, s);
  return cycle_by_cycle(summarize(trip, s), &cs, s);
}

}  // namespace hevsim::j1711
