// The arithmetic of report.sae_j1711 over several runs (a procedure's CD test as one trip) and for
// vehicles without a charger (SAE J1711's HEV test); see j1711_core.hpp and docs/procedures.md.
#include <algorithm>
#include <cmath>

#include "j1711_core.hpp"

namespace hevsim::j1711 {

void add(Sums& a, const Sums& b) {
  a.m += b.m;
  a.fuel_kwh += b.fuel_kwh;
  a.dc_kwh += b.dc_kwh;
  a.chem_kwh += b.chem_kwh;
  a.wheel_pos_kwh += b.wheel_pos_kwh;
  a.any_cs = a.any_cs || b.any_cs;
}

bool charge_sustaining_cycle(double chem_out_kwh, double fuel_kwh, double wheel_pos_kwh, double pct) {
  const double ref = fuel_kwh > 0 ? fuel_kwh : wheel_pos_kwh;
  return ref > 0 && std::fabs(100.0 * -chem_out_kwh / ref) <= pct;
}

TripSums concatenate(const std::vector<TripSums>& runs, const std::vector<std::string>& labels, const Settings& s) {
  TripSums t;
  const std::size_t nc = runs.size();
  t.first_cs_cycle = !s.plug_in ? (nc > 0 ? 0 : nc) : s.first_cs_cycle != kJudge ? std::min(s.first_cs_cycle, nc) : nc;
  for (std::size_t i = 0; i < nc; ++i) {
    const TripSums& r = runs[i];
    if (i == 0) {
      t.initial_soc_pct = r.initial_soc_pct;
      t.has_genset = r.has_genset;
    }
    t.cycles.push_back({i < labels.size() ? labels[i] : "run " + std::to_string(i + 1), t.n, t.n + r.n});
    t.cycle.push_back(r.all);
    if (s.plug_in && s.first_cs_cycle == kJudge && t.first_cs_cycle == nc &&
        charge_sustaining_cycle(r.all.chem_kwh, r.all.fuel_kwh, r.all.wheel_pos_kwh, s.cd_end_nec_pct))
      t.first_cs_cycle = i;
    if (i >= t.first_cs_cycle) add(t.cs_test, r.all);
    add(t.cd, r.cd);
    add(t.cs, r.cs);
    add(t.all, r.all);
    if (t.first_cs < 0 && r.first_cs >= 0) {
      t.first_cs = static_cast<long>(t.n) + r.first_cs;
      t.soc_before_cs = r.first_cs == 0 ? r.initial_soc_pct : r.soc_before_cs;
    }
    t.gen_kwh += r.gen_kwh;
    t.gen_fuel_kwh += r.gen_fuel_kwh;
    t.final_soc_pct = r.final_soc_pct;
    t.n += r.n;
  }
  return t;
}

void as_charge_sustaining(TripSums& t) {
  add(t.cs, t.cd);
  t.cs.any_cs = t.n > 0;
  t.cd = Sums();
  for (Sums& c : t.cycle) c.any_cs = c.m > 0 || c.fuel_kwh > 0 || c.any_cs;
  t.first_cs_cycle = 0;
  t.cs_test = t.all;
  if (t.n > 0) {
    t.first_cs = 0;
    t.soc_before_cs = t.initial_soc_pct;
  }
}

Json hev_cs_test(const TripSums& t, const Settings& s, double lhv_mj_per_kg, double density_kg_per_l) {
  const Sums& x = t.all;
  Json j = Json::object();
  j["distance_km"] = x.km();
  j["fuel_kwh"] = x.fuel_kwh;
  j["battery_chemical_kwh"] = x.chem_kwh;
  j["nec_kwh"] = -x.chem_kwh;
  const bool defined = x.fuel_kwh > 0;
  j["nec_pct"] = defined ? Json(cs_nec_pct(x.chem_kwh, x.fuel_kwh)) : Json();
  const bool balanced = cs_charge_balanced(x.chem_kwh, x.fuel_kwh, s.cs_nec_tolerance_pct);
  j["nec_tolerance_pct"] = s.cs_nec_tolerance_pct;
  j["nec_within_tolerance"] = balanced;
  // Why a refusal outside the tolerance: J1711-2010 takes a CS result only from a charge-balanced
  // test (or corrects by a regression over several tests, Appendix C, which one run cannot give);
  // J1711-2023's standard S-factor was not available here.
  j["status"] = !defined || x.km() <= 0 ? "no_fuel" : balanced ? "ok" : "not_charge_balanced";
  j["correction"] = "none: within the tolerance the fuel counts as it is; outside it no figure is given";
  const bool ok = balanced && x.km() > 0;
  j["fuel_wh_per_km"] = ok ? Json(x.fuel_kwh * 1000.0 / x.km()) : Json();
  const bool vol = ok && lhv_mj_per_kg > 0 && density_kg_per_l > 0;
  const double litres = vol ? x.fuel_kwh * 3.6 / lhv_mj_per_kg / density_kg_per_l : 0.0;
  j["l_per_100km"] = vol ? Json(100.0 * litres / x.km()) : Json();
  j["mpg_us"] = vol ? Json((x.km() / kKmPerMile) / (litres / 3.785411784)) : Json();
  j["fuel_lhv_mj_per_kg"] = lhv_mj_per_kg > 0 ? Json(lhv_mj_per_kg) : Json();
  j["fuel_density_kg_per_l"] = density_kg_per_l > 0 ? Json(density_kg_per_l) : Json();
  return j;
}

}  // namespace hevsim::j1711
