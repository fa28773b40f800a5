// SAE J1711 / J2841 arithmetic of report.sae_j1711; see j1711_core.hpp for the per-interval
// quantities and docs/battery_strategy_ec.md for the definitions and their sources.
//
// SOC correction (both methods): E_fuel,corrected = E_fuel + E_chem,out / eta, where E_chem,out is
// the chemical energy the battery gave (negative when it gained) and eta the energy-to-fuel
// efficiency: the run's sum(genset_elec_kw) / sum(fuel_kw) over intervals with fuel, or the
// parameter soc_correction_efficiency when set. A run that ends at its start SOC has
// E_chem,out = 0 and gets no correction, whatever its R I^2 losses.
// AC electric energy = E_chem,out / charger_efficiency: what the wall delivers to restore it.
#include "j1711_core.hpp"

#include <algorithm>
#include <cmath>
#include <hevsim/diagnostics.hpp>

namespace hevsim::j1711 {

namespace {

// data/components/sae_j2841_uf.yaml, curves.FUF and curves.MDIUF (SAE J2841 as quoted by EPA OMEGA).
const UfCurve kFuf{"fuf", 399.0, {10.52, -7.282, -26.37, 79.08, -77.36, 26.07}};
const UfCurve kMdiuf{"mdiuf", 400.0, {13.1, -18.7, 5.22, 8.15, 3.53, -1.34, -4.01, -3.90, -1.15, 3.88}};

Json per_km(double kwh, double km) { return km > 0 ? Json(kwh * 1000.0 / km) : Json(); }

void accumulate(Sums& s, const TripAccumulator::Interval& x, double dt, double h) {
  // (x.mode_cs is forced to 1 by the caller for a vehicle without a charger.)
  s.m += x.speed_mps * dt;
  s.fuel_kwh += x.fuel_kw * h;
  s.dc_kwh += x.battery_kw * h;
  s.chem_kwh += (x.battery_kw + x.battery_loss_kw) * h;
  s.wheel_pos_kwh += std::max(x.wheel_power_kw, 0.0) * h;
  s.any_cs = s.any_cs || x.mode_cs != 0;
}

/// The energy |NEC| is judged against: the fuel energy, or the positive tractive energy of a
/// stretch without fuel (0: nothing to judge).
double nec_basis_kwh(const Sums& x) { return x.fuel_kwh > 0 ? x.fuel_kwh : x.wheel_pos_kwh; }

/// J1711's end of the CD test: a cycle whose |NEC| is within cd_end_nec_pct of its basis.
bool charge_sustaining(const Sums& x, double cd_end_nec_pct) {
  return charge_sustaining_cycle(x.chem_kwh, x.fuel_kwh, x.wheel_pos_kwh, cd_end_nec_pct);
}

}  // namespace

double cs_nec_pct(double chem_out_kwh, double fuel_kwh) { return -100.0 * chem_out_kwh / fuel_kwh; }

bool cs_charge_balanced(double chem_out_kwh, double fuel_kwh, double tolerance_pct) {
  return fuel_kwh > 0 && std::fabs(cs_nec_pct(chem_out_kwh, fuel_kwh)) <= tolerance_pct;
}

namespace {

struct Conversion {
  double eta;
  const char* source;
};

/// The energy-to-fuel efficiency of the SOC correction for run `t`; throws when there is none.
Conversion conversion(const TripSums& t, const Settings& s, const std::string& what) {
  if (s.soc_correction_efficiency > 0) return {s.soc_correction_efficiency, "parameter soc_correction_efficiency"};
  const double eta = genset_average_efficiency(t);
  if (eta > 0) return {eta, "genset_elec_kw / fuel_kw over the run's intervals with fuel"};
  throw RuntimeError("report.sae_j1711: " + what +
                     " needs an energy-to-fuel efficiency for its SOC correction, but the run has " +
                     (t.has_genset ? "no positive gen-set output per fuel (sum genset_elec_kw / sum fuel_kw)"
                                   : "no genset_elec_kw column") +
                     "; set soc_correction_efficiency in the report section");
}

/// Eq. (17) for fuel and AC electricity; null without a CS consumption.
void weighted(Json& j, bool have_cs, double fuel_cd_term, double ac_cd_term, double uf, double cs_fuel_wpk) {
  if (!have_cs) {
    j["uf_weighted_fuel_wh_per_km"] = Json();
    j["uf_weighted_ac_wh_per_km"] = Json();
    j["uf_weighted_total_wh_per_km"] = Json();
    return;
  }
  // Why no CS electricity: the CS consumption is corrected to zero net energy change.
  const double fuel = fuel_cd_term + cs_fuel_wpk * (1.0 - uf), ac = ac_cd_term;
  j["uf_weighted_fuel_wh_per_km"] = fuel;
  j["uf_weighted_ac_wh_per_km"] = ac;
  j["uf_weighted_total_wh_per_km"] = fuel + ac;
}

}  // namespace

const UfCurve& uf_curve(const std::string& name) { return name == "mdiuf" ? kMdiuf : kFuf; }

double utility_factor(const UfCurve& u, double miles) {
  if (!(miles > 0)) return 0.0;
  const double x = std::min(2.0, miles / u.nd_mi);  // Why the clamp: OMEGA's utility_factors.py
  double s = 0, xp = 1;
  for (double ci : u.c) {
    xp *= x;
    s += ci * xp;
  }
  return 1.0 - std::exp(-s);
}

std::vector<Cycle> cycles_from_parts(const std::vector<std::pair<std::string, std::size_t>>& parts, std::size_t n) {
  std::vector<Cycle> out;
  if (n == 0) return out;
  std::vector<std::pair<std::string, std::size_t>> p;
  for (const auto& q : parts) p.emplace_back(q.first, std::min(q.second, n));
  if (p.empty()) p.emplace_back("whole trip", 0);
  if (p.front().second > 0) p.insert(p.begin(), {"before " + p.front().first, 0});
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t end = i + 1 < p.size() ? p[i + 1].second : n;
    if (end > p[i].second) out.push_back({p[i].first, p[i].second, end});
  }
  return out;
}

const std::vector<std::string>& headline_keys() {
  static const std::vector<std::string> k = {"cd_range_km",
                                             "cd_range_mi",
                                             "utility_factor",
                                             "cd_fuel_wh_per_km",
                                             "cd_dc_wh_per_km",
                                             "cd_ac_wh_per_km",
                                             "cs_distance_km",
                                             "cs_fuel_wh_per_km",
                                             "cs_fuel_corrected_wh_per_km",
                                             "uf_weighted_fuel_wh_per_km",
                                             "uf_weighted_ac_wh_per_km",
                                             "uf_weighted_total_wh_per_km"};
  return k;
}

TripAccumulator::TripAccumulator(std::vector<Cycle> cycles, double dt_s, bool has_genset, const Settings& s)
    : dt_(dt_s), h_(dt_s / 3600.0), cd_end_pct_(s.cd_end_nec_pct), plug_in_(s.plug_in) {
  t_.has_genset = has_genset;
  t_.cycles = std::move(cycles);
  t_.cycle.resize(t_.cycles.size());
  t_.first_cs_cycle = t_.cycles.size();
  // Why: a vehicle without a charger has no CD test; every cycle is charge sustaining.
  if (!plug_in_ && !t_.cycles.empty()) t_.first_cs_cycle = 0;
}

void TripAccumulator::add(const Interval& in) {
  Interval x = in;
  if (!plug_in_) x.mode_cs = 1;
  const std::size_t nc = t_.cycles.size();
  // A cycle is judged when it is over: the first that sustains charge starts the CS test.
  while (c_ < nc && k_ >= t_.cycles[c_].end) {
    if (t_.first_cs_cycle == nc && charge_sustaining(t_.cycle[c_], cd_end_pct_)) {
      t_.first_cs_cycle = c_;
      t_.cs_test = t_.cycle[c_];
    }
    ++c_;
  }
  if (c_ < nc && k_ >= t_.cycles[c_].first) accumulate(t_.cycle[c_], x, dt_, h_);
  if (t_.first_cs_cycle < nc) accumulate(t_.cs_test, x, dt_, h_);
  accumulate(t_.all, x, dt_, h_);
  accumulate(x.mode_cs == 0 ? t_.cd : t_.cs, x, dt_, h_);
  if (x.mode_cs != 0 && t_.first_cs < 0) {
    t_.first_cs = static_cast<long>(k_);
    t_.soc_before_cs = t_.final_soc_pct;
  }
  if (t_.has_genset && x.fuel_kw > 0) {
    t_.gen_kwh += x.genset_elec_kw;
    t_.gen_fuel_kwh += x.fuel_kw;
  }
  t_.final_soc_pct = x.soc_pct;
  ++k_;
}

TripSums TripAccumulator::finish(double initial_soc_pct) {
  const std::size_t nc = t_.cycles.size();
  for (; c_ < nc; ++c_)
    if (t_.first_cs_cycle == nc && charge_sustaining(t_.cycle[c_], cd_end_pct_)) {
      t_.first_cs_cycle = c_;
      t_.cs_test = t_.cycle[c_];
    }
  t_.n = k_;
  t_.initial_soc_pct = initial_soc_pct;
  if (t_.first_cs == 0) t_.soc_before_cs = initial_soc_pct;
  return std::move(t_);
}

TripSums summarize(const TripView& t, const Settings& s) {
  TripAccumulator acc(t.cycles, t.dt_s, t.genset_elec_kw != nullptr, s);
  TripAccumulator::Interval x;
  for (std::size_t k = 0; k < t.n; ++k) {
    x.speed_mps = t.speed_mps[k];
    x.mode_cs = t.mode_cs[k];
    x.fuel_kw = t.fuel_kw[k];
    x.battery_kw = t.battery_kw[k];
    x.battery_loss_kw = t.battery_loss_kw[k];
    x.soc_pct = t.soc_pct[k];
    x.genset_elec_kw = t.genset_elec_kw ? t.genset_elec_kw[k] : 0.0;
    x.wheel_power_kw = t.wheel_power_kw ? t.wheel_power_kw[k] : 0.0;
    acc.add(x);
  }
  return acc.finish(t.initial_soc_pct);
}

double genset_average_efficiency(const TripSums& t) {
  if (!t.has_genset) return -1;
  return t.gen_fuel_kwh > 0 ? t.gen_kwh / t.gen_fuel_kwh : -1;
}

Json paper_trip_level(const TripSums& t, const Settings& s) {
  const Sums& cd = t.cd;
  const Sums& cs = t.cs;
  const long first_cs = t.first_cs;
  const double cd_km = cd.km(), cs_km = cs.km();
  const double uf = utility_factor(uf_curve(s.uf_curve), cd_km / kKmPerMile);
  Json j = Json::object();
  j["cd_range_km"] = cd_km;
  j["cd_range_mi"] = cd_km / kKmPerMile;
  j["utility_factor"] = uf;
  j["cd_fuel_kwh"] = cd.fuel_kwh;
  j["cd_battery_dc_kwh"] = cd.dc_kwh;
  j["cd_battery_chemical_kwh"] = cd.chem_kwh;
  j["cd_fuel_wh_per_km"] = per_km(cd.fuel_kwh, cd_km);
  j["cd_dc_wh_per_km"] = per_km(cd.dc_kwh, cd_km);
  j["cd_ac_wh_per_km"] = per_km(cd.chem_kwh / s.charger_efficiency, cd_km);
  const bool reached = first_cs >= 0;
  j["cs_reached"] = reached;
  j["cs_distance_km"] = cs_km;
  j["cs_entry_soc_pct"] = !reached ? Json() : Json(first_cs == 0 ? t.initial_soc_pct : t.soc_before_cs);
  j["cs_final_soc_pct"] = !reached ? Json() : Json(t.final_soc_pct);
  j["cs_fuel_kwh"] = cs.fuel_kwh;
  j["cs_battery_dc_kwh"] = cs.dc_kwh;
  j["cs_battery_chemical_kwh"] = cs.chem_kwh;
  j["cs_fuel_wh_per_km"] = per_km(cs.fuel_kwh, cs_km);
  const bool have_cs = reached && cs_km > 0;
  double cs_corr = cs.fuel_kwh;
  if (have_cs) {
    const Conversion c = conversion(t, s, "the CS part (paper_trip_level)");
    cs_corr = cs.fuel_kwh + cs.chem_kwh / c.eta;
    j["soc_correction_efficiency"] = c.eta;
    j["soc_correction_efficiency_source"] = c.source;
    j["cs_fuel_corrected_kwh"] = cs_corr;
  } else {
    j["soc_correction_efficiency"] = Json();
    j["soc_correction_efficiency_source"] = Json();
    j["cs_fuel_corrected_kwh"] = Json();
  }
  j["cs_fuel_corrected_wh_per_km"] = have_cs ? per_km(cs_corr, cs_km) : Json();
  const double cd_fuel_wpk = cd_km > 0 ? cd.fuel_kwh * 1000.0 / cd_km : 0.0;
  const double cd_ac_wpk = cd_km > 0 ? cd.chem_kwh / s.charger_efficiency * 1000.0 / cd_km : 0.0;
  weighted(j, have_cs, cd_fuel_wpk * uf, cd_ac_wpk * uf, uf, have_cs ? cs_corr * 1000.0 / cs_km : 0.0);
  return j;
}

namespace {

/// One cycle's row of the per-cycle table; returns whether it meets the charge-sustaining criterion.
bool cycle_row(const Sums& x, const Cycle& c, std::size_t index, const Settings& s, Json& row) {
  const double nec = -x.chem_kwh;
  const char* basis = x.fuel_kwh > 0 ? "fuel" : x.wheel_pos_kwh > 0 ? "tractive" : "none";
  const double ref = nec_basis_kwh(x);
  row = Json::object();
  row["cycle"] = index + 1;
  row["label"] = c.label;
  row["first_interval"] = c.first;
  row["intervals"] = c.end - c.first;
  row["distance_km"] = x.km();
  row["fuel_kwh"] = x.fuel_kwh;
  row["battery_dc_kwh"] = x.dc_kwh;
  row["battery_chemical_kwh"] = x.chem_kwh;
  row["ac_kwh"] = x.chem_kwh / s.charger_efficiency;
  row["fuel_wh_per_km"] = per_km(x.fuel_kwh, x.km());
  row["dc_wh_per_km"] = per_km(x.dc_kwh, x.km());
  row["ac_wh_per_km"] = per_km(x.chem_kwh / s.charger_efficiency, x.km());
  row["nec_kwh"] = nec;
  row["nec_basis"] = basis;
  row["nec_basis_kwh"] = ref;
  // Why a cycle without fuel or tractive energy never ends CD: it holds no driving to judge.
  row["nec_pct"] = ref > 0 ? Json(100.0 * nec / ref) : Json();
  return charge_sustaining(x, s.cd_end_nec_pct);
}

struct CsTest {
  Sums sums;
  bool have = false;
  std::string status;
  double corrected_wpk = 0;
  Json json = Json::object();
};

/// The charge-sustaining test: `separate` when given, else the trip's cycles from `first_cs` on.
CsTest charge_sustaining_test(const TripSums& t, std::size_t first_cs, const TripSums* separate, const Settings& s) {
  CsTest r;
  Sums& cs = r.sums;
  Json& test = r.json;
  const TripSums* cs_run = nullptr;
  if (separate) {
    cs = separate->all;
    cs_run = separate;
    test["source"] = "separate_run";
    test["cycles"] = separate->cycles.size();
  } else if (first_cs < t.cycles.size()) {
    cs = t.cs_test;
    cs_run = &t;
    test["source"] = "same_trip";
    test["cycles"] = t.cycles.size() - first_cs;
  } else {
    test["source"] = "none";
    test["cycles"] = 0;
  }
  r.have = cs_run && cs.km() > 0;
  test["distance_km"] = cs.km();
  test["fuel_kwh"] = cs.fuel_kwh;
  test["battery_dc_kwh"] = cs.dc_kwh;
  test["battery_chemical_kwh"] = cs.chem_kwh;
  test["nec_kwh"] = -cs.chem_kwh;
  const bool nec_defined = cs.fuel_kwh > 0;
  test["nec_pct"] = nec_defined ? Json(cs_nec_pct(cs.chem_kwh, cs.fuel_kwh)) : Json();
  const bool balanced = cs_charge_balanced(cs.chem_kwh, cs.fuel_kwh, s.cs_nec_tolerance_pct);
  test["nec_within_tolerance"] = balanced;
  r.status = !r.have ? "no_cs_test" : balanced ? "ok" : "cs_test_not_charge_balanced";
  if (r.have) {
    const Conversion c = conversion(*cs_run, s, "the CS test (cycle_by_cycle)");
    const double corr = cs.fuel_kwh + cs.chem_kwh / c.eta;
    r.corrected_wpk = corr * 1000.0 / cs.km();
    test["soc_correction_efficiency"] = c.eta;
    test["soc_correction_efficiency_source"] = c.source;
    test["fuel_corrected_kwh"] = corr;
  } else {
    test["soc_correction_efficiency"] = Json();
    test["soc_correction_efficiency_source"] = Json();
    test["fuel_corrected_kwh"] = Json();
  }
  return r;
}

}  // namespace

Json cycle_by_cycle(const TripSums& t, const TripSums* cs_test, const Settings& s) {
  const UfCurve& u = uf_curve(s.uf_curve);
  const std::size_t nc = t.cycles.size();
  const std::vector<Sums>& sums = t.cycle;
  std::vector<Json> rows(nc);
  std::size_t first_cs = nc;  // J1711: the first cycle meeting the criterion ends the CD test
  for (std::size_t i = 0; i < nc; ++i)
    if (cycle_row(sums[i], t.cycles[i], i, s, rows[i]) && first_cs == nc) first_cs = i;
  if (!s.plug_in) first_cs = nc > 0 ? 0 : nc;                                              // no charger: no CD test
  if (s.plug_in && s.first_cs_cycle != kJudge) first_cs = std::min(s.first_cs_cycle, nc);  // the procedure's
  if (first_cs != t.first_cs_cycle)
    throw RuntimeError(
        "report.sae_j1711: the trip was summed with another end-of-CD criterion than it is reported with");
  const std::size_t n_cd = first_cs;
  // The transition cycle: the last CD cycle when CS cycles follow it or the strategy entered CS in it.
  const bool has_transition = n_cd > 0 && (n_cd < nc || sums[n_cd - 1].any_cs);
  double d_km = 0, uf_prev = 0, wf = 0, wdc = 0, wac = 0;
  Json table = Json::array();
  for (std::size_t i = 0; i < nc; ++i) {
    d_km += sums[i].km();
    Json& row = rows[i];
    row["cumulative_distance_km"] = d_km;
    if (i < n_cd) {
      const double uf_d = utility_factor(u, d_km / kKmPerMile);
      const double uf_i = uf_d - uf_prev;
      uf_prev = uf_d;
      row["phase"] = has_transition && i + 1 == n_cd ? "transition" : "cd";
      row["uf_weight"] = uf_i;
      // Why skip a cycle without distance: its UF weight is zero and its per-km figures undefined.
      if (sums[i].km() > 0) {
        wf += uf_i * sums[i].fuel_kwh * 1000.0 / sums[i].km();
        wdc += uf_i * sums[i].dc_kwh * 1000.0 / sums[i].km();
        wac += uf_i * sums[i].chem_kwh / s.charger_efficiency * 1000.0 / sums[i].km();
      }
    } else {
      row["phase"] = "cs";
      row["uf_weight"] = Json();
    }
    table.push_back(row);
  }
  double dn_km = 0;
  for (std::size_t i = 0; i < n_cd; ++i) dn_km += sums[i].km();
  const double uf_n = utility_factor(u, dn_km / kKmPerMile);

  Json j = Json::object();
  j["cd_end_nec_pct"] = s.cd_end_nec_pct;
  j["cs_nec_tolerance_pct"] = s.cs_nec_tolerance_pct;
  if (!s.plug_in) j["plug_in"] = false;
  j["cycles"] = table;
  j["cd_cycles"] = n_cd;
  j["transition_cycle"] = has_transition ? Json(n_cd) : Json();
  j["cd_range_km"] = dn_km;
  j["cd_range_mi"] = dn_km / kKmPerMile;
  j["utility_factor"] = uf_n;
  // UF-weighted means over the CD cycles (sum_i UF_i EC_i / UF(D_n)).
  j["cd_fuel_wh_per_km"] = uf_n > 0 ? Json(wf / uf_n) : Json();
  j["cd_dc_wh_per_km"] = uf_n > 0 ? Json(wdc / uf_n) : Json();
  j["cd_ac_wh_per_km"] = uf_n > 0 ? Json(wac / uf_n) : Json();

  const CsTest cs = charge_sustaining_test(t, first_cs, cs_test, s);
  j["cs_test"] = cs.json;
  j["status"] = cs.status;
  j["cs_distance_km"] = cs.have ? Json(cs.sums.km()) : Json();
  j["cs_fuel_wh_per_km"] = cs.have ? per_km(cs.sums.fuel_kwh, cs.sums.km()) : Json();
  j["cs_fuel_corrected_wh_per_km"] = cs.have ? Json(cs.corrected_wpk) : Json();
  weighted(j, cs.status == "ok", wf, wac, uf_n, cs.corrected_wpk);
  return j;
}

}  // namespace hevsim::j1711
