// procedure.epa_label: window-sticker values from one procedure (procedure: epa_label), for every
// vehicle type, the way FASTSim's simdrivelabel gives them from one call:
//   runs: the city cycle (UDDS) and the highway cycle (HWFET), each as SAE J1711 asks for the vehicle
//     (j1711_sequence.hpp): a plug-in's CD test and CS test; a hybrid's or a conventional car's
//     test, once; an electric car's, once. Each cycle's first run starts at the battery's own SOC.
//   figures (label_core.hpp): unadjusted and derived five-cycle city, highway and combined fuel
//     economy (mpg, L/100 km); electric consumption (kWh/100 mi at the wall, mpge); for plug-ins
//     the UF-weighted values (SAE J2841, UF_i = UF(D_i) - UF(D_i-1) per CD cycle, 1 - UF(D_n) for the
//     CS test) and the all-electric range (the city CD test's distance until the engine first burns
//     fuel); for electric cars the range on the usable energy (FASTSim's netRangeMiles).
// Equations, sources and a worked example: docs/procedures.md.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <hevsim/text.hpp>

#include "j1711_sequence.hpp"
#include "label_core.hpp"

namespace {

namespace j1711 = hevsim::j1711;
namespace label = hevsim::label;
using hevsim::Json;

/// What a run's rows give the label: distance before the first fuel, gen-set output per fuel.
class LabelStream final : public hevsim::ReportStream {
 public:
  LabelStream(std::size_t speed, std::size_t fuel, std::size_t gen, double dt)
      : v_(speed), f_(fuel), g_(gen), dt_(dt) {}
  void row(std::size_t, const double* x) override {
    const double fuel = f_ != kNone ? x[f_] : 0.0;
    if (fuel > 0) {
      fired = true;
      if (g_ != kNone) {
        gen_kwh += x[g_];
        gen_fuel_kwh += fuel;
      }
    }
    if (!fired) m_before_fuel += x[v_] * dt_;
  }
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  bool fired = false;
  double m_before_fuel = 0, gen_kwh = 0, gen_fuel_kwh = 0;

 private:
  std::size_t v_, f_, g_;
  double dt_;
};

enum class Kind { conventional, hybrid, plug_in, electric };
const char* name(Kind k) {
  return k == Kind::conventional ? "conventional"
         : k == Kind::hybrid     ? "hybrid"
         : k == Kind::plug_in    ? "plug_in"
                                 : "electric";
}

class EpaLabel final : public hevsim::Procedure {
 public:
  struct Params {
    std::string coefficients, uf_curve;
    double charger_efficiency, cs_nec_tolerance_pct, cd_end_nec_pct, soc_correction_efficiency;
    int max_cd_cycles;
  };
  static hevsim::Spec<Params> spec();
  EpaLabel(const Params& p, hevsim::Context& ctx) : p_(p) {
    for (const char* c : {"udds", "hwfet"}) {
      hevsim::Value sec = hevsim::Value::map({});
      sec.set("type", hevsim::Value::scalar("cycle.standard", {}));
      sec.set("name", hevsim::Value::scalar(c, {}, true));
      traces_.push_back(ctx.create<hevsim::Cycle>(sec)->trace());
    }
  }
  bool uses_scenario_cycle() const override { return false; }
  std::size_t max_runs() const override { return 2 * (static_cast<std::size_t>(p_.max_cd_cycles) + 1); }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    if (!plan.powertrain) report.error("type", "the window-sticker values need a powertrain section");
    if (plan.powertrain && plan.powertrain->fuel_lhv_mj_per_kg() > 0 && !(plan.fuel_density_kg_per_l > 0))
      report.error("type", "the fuel's density is needed for gallons and litres: give fuel: {density_kg_per_l: ...}");
  }

  std::unique_ptr<hevsim::ReportStream> open(const hevsim::RunStart& run) const override {
    const auto& c = *run.columns;
    auto find = [&](const char* n) {
      for (std::size_t i = 0; i < c.size(); ++i)
        if (c[i] == n) return i;
      return LabelStream::kNone;
    };
    return std::make_unique<LabelStream>(find("speed_mps"), find("fuel_kw"), find("genset_elec_kw"), run.dt_s);
  }

  bool next(const hevsim::Plan& plant, const std::vector<hevsim::RunRecord>& done,
            hevsim::ProcedureRun& out) const override {
    const Kind k = kind(plant);
    for (std::size_t c = 0; c < 2; ++c) {
      j1711::Sequence q;
      q.prefix = c == 0 ? "city_" : "highway_";
      q.trace = traces_[c];
      q.plug_in = k == Kind::plug_in;
      q.max_cd_cycles = p_.max_cd_cycles;
      q.cd_end_nec_pct = p_.cd_end_nec_pct;
      // Why: each cycle's test starts where the first run started (a charged battery for a plug-in).
      q.first_soc_pct = done.empty() || !plant.battery ? -1 : done.front().totals->soc_initial_pct;
      if (j1711::next_run(q, j1711::of_sequence(done, q.prefix), out)) return true;
    }
    return false;
  }

  Json compute(const std::vector<hevsim::RunRecord>& runs) const override;

 private:
  static Kind kind(const hevsim::Plan& p) {
    if (!p.battery) return Kind::conventional;
    if (!(p.powertrain->fuel_lhv_mj_per_kg() > 0)) return Kind::electric;
    return p.powertrain->charger_kw() > 0 ? Kind::plug_in : Kind::hybrid;
  }
  struct Cycle;
  Cycle cycle(const std::vector<hevsim::RunRecord>& runs, std::size_t c, Kind k, Json& warnings) const;
  Params p_;
  std::vector<hevsim::CycleTrace> traces_;
};

hevsim::Spec<EpaLabel::Params> EpaLabel::spec() {
  hevsim::Spec<Params> s;
  s.choice("coefficients", &Params::coefficients, {"2017", "2008"},
           "EPA's derived five-cycle coefficients: the 2017 set or the 2008 set.")
      .def("2017")
      .reason("FASTSim uses the 2017 set for model years from 2017 (its longparams.json LD_FE_Adj_Coef).");
  s.choice("uf_curve", &Params::uf_curve, {"mdiuf", "fuf"}, "SAE J2841 curve for the plug-in's UF-weighted values.")
      .def("mdiuf")
      .reason("The multi-day individual UF is the label's (EPA OMEGA labelUF, data/components/sae_j2841_uf.yaml).");
  s.number("charger_efficiency", &Params::charger_efficiency, "", "Wall (AC) to battery chemical energy.")
      .def(0.83)
      .gt(0)
      .le(1)
      .reason("The paper's 83 % (section 2.5), as report.sae_j1711's default; not a measured charger.");
  s.number("cs_nec_tolerance_pct", &Params::cs_nec_tolerance_pct, "%",
           "A hybrid's test counts only when its |NEC| <= this % of its fuel energy (no figure otherwise).")
      .def(1.0)
      .gt(0)
      .le(100)
      .reason("SAE J1711-2010's 1 % (SAE paper 2026-01-0422's abstract); as report.sae_j1711's.");
  s.number("cd_end_nec_pct", &Params::cd_end_nec_pct, "%", "A plug-in's end-of-CD criterion, as procedure.sae_j1711.")
      .def(1.0)
      .gt(0)
      .le(100)
      .reason("UNVERIFIED (J1711's section 3.9.1 not retrieved); the same value as procedure.sae_j1711's.");
  s.number("soc_correction_efficiency", &Params::soc_correction_efficiency, "",
           "A plug-in's CS test is corrected to zero NEC at this energy-to-fuel efficiency; 0: its gen-set average.")
      .def(0.0)
      .ge(0)
      .le(1)
      .reason("As report.sae_j1711: the run's sum(genset_elec_kw) / sum(fuel_kw), else this must be set.");
  s.integer("max_cd_cycles", &Params::max_cd_cycles, "", "The most cycles of a plug-in's CD test, per cycle type.")
      .def(30)
      .ge(1)
      .le(200)
      .reason("As procedure.sae_j1711: a bound for a vehicle that never sustains charge.");
  return s;
}

/// One cycle type's figures: unadjusted and adjusted fuel (gal/mi) and wall electricity (kWh/mi).
struct EpaLabel::Cycle {
  bool ok = false;
  double fuel_gpm = 0, fuel_gpm_adj = 0, elec_kpm = 0, elec_kpm_adj = 0;  // per mile
  double cd_elec_kpm_adj = 0, cs_gpm_adj = 0, uf = 0, cd_range_km = 0, aer_km = 0;
  Json json = Json::object();
};

EpaLabel::Cycle EpaLabel::cycle(const std::vector<hevsim::RunRecord>& all, std::size_t c, Kind k,
                                Json& warnings) const {
  const std::string prefix = c == 0 ? "city_" : "highway_";
  const label::Coefficients& co = label::coefficients(p_.coefficients);
  const double I = c == 0 ? co.city_intercept : co.highway_intercept, S = c == 0 ? co.city_slope : co.highway_slope;
  const auto runs = j1711::of_sequence(all, prefix);
  Cycle r;
  const hevsim::RunRecord* cs = nullptr;
  for (const auto* x : runs)
    if (x->phase == prefix + j1711::kPhaseCs) cs = x;
  if (!cs) return r;
  const hevsim::RunTotals& t = *cs->totals;
  const double lhv = t.fuel_lhv_mj_per_kg, rho = t.fuel_density_kg_per_l;
  const double mi = t.distance_km / label::kKmPerMile;
  auto gpm = [&](double fuel_kwh, double miles) {
    return fuel_kwh > 0 ? label::gallons(fuel_kwh, lhv, rho) / miles : 0.0;
  };
  auto gpm_adj = [&](double g) { return g > 0 ? 1.0 / label::adjust(1.0 / g, I, S) : 0.0; };
  auto kpm_adj = [&](double e) {  // wall kWh per mile, adjusted through mpge
    return e > 0 ? label::kKwhPerGge / label::adjust_electric(label::kKwhPerGge / e, I, S) : 0.0;
  };
  if (k == Kind::electric) {
    r.elec_kpm = t.battery_chemical_out_kwh / p_.charger_efficiency / mi;
    r.elec_kpm_adj = kpm_adj(r.elec_kpm);
    r.ok = r.elec_kpm > 0;
  } else if (k != Kind::plug_in) {
    // A hybrid's test counts only charge balanced (J1711-2010); a conventional car has no battery.
    const double nec = t.fuel_kwh > 0 ? j1711::cs_nec_pct(t.battery_chemical_out_kwh, t.fuel_kwh) : 0.0;
    r.json["nec_pct"] = nec;
    r.ok = j1711::cs_charge_balanced(t.battery_chemical_out_kwh, t.fuel_kwh, p_.cs_nec_tolerance_pct);
    if (!r.ok)
      warnings.push_back(prefix.substr(0, prefix.size() - 1) + " test: |NEC| " + hevsim::format_number(std::fabs(nec)) +
                         " % of the fuel energy is beyond the " + hevsim::format_number(p_.cs_nec_tolerance_pct) +
                         " % tolerance: no fuel economy is given");
    r.fuel_gpm = gpm(t.fuel_kwh, mi);
    r.fuel_gpm_adj = gpm_adj(r.fuel_gpm);
  } else {
    // A plug-in: J1711 CD cycles weighted by UF_i, the CS test (corrected to zero NEC) by 1 - UF(D_n).
    const j1711::UfCurve& u = j1711::uf_curve(p_.uf_curve);
    const std::size_t first_cs = j1711::first_cs_index(runs, prefix, p_.cd_end_nec_pct);
    auto* st = static_cast<const LabelStream*>(cs->stream);
    const double eta = p_.soc_correction_efficiency > 0 ? p_.soc_correction_efficiency
                       : st && st->gen_fuel_kwh > 0     ? st->gen_kwh / st->gen_fuel_kwh
                                                        : 0.0;
    if (!(eta > 0))
      throw hevsim::RuntimeError(
          "procedure.epa_label: the CS test needs an energy-to-fuel efficiency for its SOC correction: the run has no "
          "gen-set output per fuel; set soc_correction_efficiency");
    const double cs_fuel = t.fuel_kwh + t.battery_chemical_out_kwh / eta;
    r.cs_gpm_adj = gpm_adj(gpm(cs_fuel, mi));
    double d_km = 0, uf_prev = 0, wf = 0, wfa = 0, we = 0, wea = 0;
    bool fired = false;
    std::size_t i = 0;
    for (const auto* x : runs) {
      if (x->phase != prefix + j1711::kPhaseCd) continue;
      const std::size_t idx = i++;
      if (first_cs != j1711::kJudge && idx >= first_cs) continue;  // the cycle meeting the criterion is CS
      const hevsim::RunTotals& ct = *x->totals;
      auto* xs = static_cast<const LabelStream*>(x->stream);
      if (c == 0 && !fired) r.aer_km = d_km + (xs ? xs->m_before_fuel / 1000.0 : ct.distance_km);
      fired = fired || (xs && xs->fired);
      d_km += ct.distance_km;
      const double uf = j1711::utility_factor(u, d_km / label::kKmPerMile), uf_i = uf - uf_prev;
      uf_prev = uf;
      const double cmi = ct.distance_km / label::kKmPerMile, g = gpm(ct.fuel_kwh, cmi);
      const double e =
          ct.battery_chemical_out_kwh > 0 ? ct.battery_chemical_out_kwh / p_.charger_efficiency / cmi : 0.0;
      wf += uf_i * g;
      wfa += uf_i * gpm_adj(g);
      we += uf_i * e;
      wea += uf_i * kpm_adj(e);
    }
    r.uf = uf_prev;
    r.cd_range_km = d_km;
    r.fuel_gpm = wf + (1 - r.uf) * gpm(cs_fuel, mi);
    r.fuel_gpm_adj = wfa + (1 - r.uf) * r.cs_gpm_adj;
    r.elec_kpm = we;
    r.elec_kpm_adj = wea;
    r.cd_elec_kpm_adj = r.uf > 0 ? wea / r.uf : 0.0;
    r.ok = mi > 0;
  }
  return r;
}

Json figures(double gpm, double gpm_adj, double kpm, double kpm_adj) {
  Json j = Json::object();
  const Json null;
  j["unadjusted_mpg"] = gpm > 0 ? Json(1.0 / gpm) : null;
  j["mpg"] = gpm_adj > 0 ? Json(1.0 / gpm_adj) : null;
  j["l_per_100km"] = gpm_adj > 0 ? Json(label::l_per_100km(1.0 / gpm_adj)) : null;
  j["unadjusted_kwh_per_100mi"] = kpm > 0 ? Json(100.0 * kpm) : null;
  j["kwh_per_100mi"] = kpm_adj > 0 ? Json(100.0 * kpm_adj) : null;
  j["kwh_per_100km"] = kpm_adj > 0 ? Json(100.0 * kpm_adj / label::kKmPerMile) : null;
  j["mpge"] = kpm_adj > 0 ? Json(label::kKwhPerGge / kpm_adj) : null;
  return j;
}

Json EpaLabel::compute(const std::vector<hevsim::RunRecord>& runs) const {
  Json j = Json::object(), warnings = Json::array();
  const hevsim::RunTotals& t0 = *runs.front().totals;
  const bool battery = t0.battery, fuel = t0.fuel_lhv_mj_per_kg > 0;
  const Kind k = !battery            ? Kind::conventional
                 : !fuel             ? Kind::electric
                 : t0.charger_kw > 0 ? Kind::plug_in
                                     : Kind::hybrid;
  j["vehicle"] = name(k);
  j["coefficients"] = p_.coefficients;
  j["cycles"] = "city: udds, highway: hwfet";
  const Cycle city = cycle(runs, 0, k, warnings), hwy = cycle(runs, 1, k, warnings);
  const double s = label::kCityShare;
  auto mix = [&](double a, double b) { return s * a + (1 - s) * b; };  // consumption: arithmetic 55/45
  const bool ok = city.ok && hwy.ok;
  j["city"] = city.ok ? figures(city.fuel_gpm, city.fuel_gpm_adj, city.elec_kpm, city.elec_kpm_adj) : Json();
  j["highway"] = hwy.ok ? figures(hwy.fuel_gpm, hwy.fuel_gpm_adj, hwy.elec_kpm, hwy.elec_kpm_adj) : Json();
  j["combined"] = ok ? figures(mix(city.fuel_gpm, hwy.fuel_gpm), mix(city.fuel_gpm_adj, hwy.fuel_gpm_adj),
                               mix(city.elec_kpm, hwy.elec_kpm), mix(city.elec_kpm_adj, hwy.elec_kpm_adj))
                     : Json();
  if (k == Kind::plug_in) {
    Json pi = Json::object();
    pi["uf_curve"] = p_.uf_curve;
    pi["city_utility_factor"] = city.uf;
    pi["highway_utility_factor"] = hwy.uf;
    pi["city_cd_range_km"] = city.cd_range_km;
    pi["all_electric_range_km"] = city.aer_km;
    pi["all_electric_range_mi"] = city.aer_km / label::kKmPerMile;
    pi["cd_kwh_per_100mi"] = ok ? Json(100.0 * mix(city.cd_elec_kpm_adj, hwy.cd_elec_kpm_adj)) : Json();
    pi["cs_mpg"] = ok ? Json(1.0 / mix(city.cs_gpm_adj, hwy.cs_gpm_adj)) : Json();
    pi["cs_l_per_100km"] = ok ? Json(label::l_per_100km(1.0 / mix(city.cs_gpm_adj, hwy.cs_gpm_adj))) : Json();
    j["plug_in"] = pi;
  }
  if (k == Kind::electric && ok) {
    // FASTSim's netRangeMiles: usable energy over the adjusted combined consumption at the battery.
    const double usable = t0.battery_capacity_kwh * t0.soc_initial_pct / 100.0;
    const double kpm_batt = mix(city.elec_kpm_adj, hwy.elec_kpm_adj) * p_.charger_efficiency;
    j["range_mi"] = usable / kpm_batt;
    j["range_km"] = usable / kpm_batt * label::kKmPerMile;
    j["usable_energy_kwh"] = usable;
  }
  j["warnings"] = warnings;
  return j;
}

}  // namespace

HEVSIM_PLUGIN(hevsim::Procedure, EpaLabel, "procedure.epa_label",
              "Window-sticker values: city (UDDS), highway (HWFET) and combined, derived five-cycle adjusted, for "
              "every vehicle type (plug-ins UF-weighted, with the all-electric range; electric cars with the range)")
