// report.sae_j1711: CD/CS energy consumption (SAE J1711 structure) and the SAE J2841 utility
// factor weighting of eq. (17), from the run's time series. Summary key "ec".
//
// Per interval k (length dt): distance d_k = speed_mps[k] dt (speed_mps is the interval mean).
//   CD = intervals with mode_cs == 0, CS = intervals with mode_cs != 0.
//   cd_range_km          = sum_CD d_k
//   cd_dc_wh_per_km      = sum_CD battery_kw dt / cd_range   (net DC out: regen counted negative)
//   cd_ac_wh_per_km      = cd_dc_wh_per_km / charger_efficiency
//   cs_fuel_wh_per_km    = sum_CS fuel_kw dt / cs_distance
//   cs_fuel_corrected    = (E_fuel,CS + E_batt,CS / eta_gs) / cs_distance, where E_batt,CS is the
//                          net DC battery energy out over CS (negative when CS ended above its
//                          entry SOC) and eta_gs = sum genset_elec_kw / sum fuel_kw over the steps
//                          with fuel: fuel the gen-set would (not) have needed to make that energy.
//   UF = UF(cd_range in miles), UF(d) = 1 - exp(-sum_i c_i (min(d/ND, 2))^i) (SAE J2841;
//        coefficients and ND quoted in data/components/sae_j2841_uf.yaml from EPA OMEGA
//        omega_model/policy/utility_factors.py; the clamp at 2 is OMEGA's).
//   eq. (17): EC_UF = EC_CD UF + EC_CS (1 - UF), for fuel (CS corrected) and AC electricity (the
//        CS electricity is zero after the correction); total = fuel + AC.
#include <hevsim/plugin.hpp>

#include <cmath>
#include <vector>

namespace {

constexpr double kKmPerMile = 1.609344;

struct UfCurve {
  double nd_mi;
  std::vector<double> c;
};

// data/components/sae_j2841_uf.yaml, curves.FUF and curves.MDIUF.
const UfCurve kFuf{399.0, {10.52, -7.282, -26.37, 79.08, -77.36, 26.07}};
const UfCurve kMdiuf{400.0, {13.1, -18.7, 5.22, 8.15, 3.53, -1.34, -4.01, -3.90, -1.15, 3.88}};

double utility_factor(const UfCurve& u, double miles) {
  if (!(miles > 0)) return 0.0;
  const double x = std::min(2.0, miles / u.nd_mi);
  double s = 0, xp = 1;
  for (double ci : u.c) {
    xp *= x;
    s += ci * xp;
  }
  return 1.0 - std::exp(-s);
}

class SaeJ1711 final : public hevsim::Report {
public:
  struct Params {
    double charger_efficiency;
    std::string uf_curve;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("charger_efficiency", &Params::charger_efficiency, "", "AC-to-DC charging efficiency for AC electric consumption.")
        .def(0.83).gt(0).le(1).reason("Paper section 2.5: a charging efficiency of 83 % was used.");
    s.choice("uf_curve", &Params::uf_curve, {"fuf", "mdiuf"}, "SAE J2841 curve: fleet UF (ND 399 mi) or multi-day individual UF (ND 400 mi).")
        .def("fuf")
        .reason("The paper cites J2841 without naming the curve; the fleet UF is J2841's curve for fleet-average consumption.");
    return s;
  }
  SaeJ1711(const Params& p, hevsim::Context&) : p_(p) {}

  std::string key() const override { return "ec"; }

  hevsim::Json compute(const hevsim::RunRecord& run) const override {
    if (!run.series) throw hevsim::RuntimeError("report.sae_j1711: the run has no time series");
    const auto& ts = *run.series;
    const char* need[] = {"mode_cs", "speed_mps", "battery_kw", "fuel_kw", "soc_pct", "genset_elec_kw"};
    for (const char* n : need)
      if (!ts.column(n))
        throw hevsim::RuntimeError(std::string("report.sae_j1711: the time series has no column '") + n +
                                   "' (a powertrain run with battery, gen-set and strategy is needed)");
    const auto& mode = *ts.column("mode_cs");
    const auto& v = *ts.column("speed_mps");
    const auto& pb = *ts.column("battery_kw");
    const auto& pf = *ts.column("fuel_kw");
    const auto& soc = *ts.column("soc_pct");
    const auto& pg = *ts.column("genset_elec_kw");
    const double dt = run.dt_s, h = dt / 3600.0;
    const std::size_t n = ts.rows();

    double soc0 = n ? soc[0] : 0.0;
    if (run.summary)
      if (const hevsim::Json* s0 = run.summary->find_path("soc.initial_pct")) soc0 = s0->number();

    double cd_m = 0, cs_m = 0, cd_batt = 0, cs_batt = 0, cd_fuel = 0, cs_fuel = 0, gen_e = 0, fuel_e = 0;
    long first_cs = -1;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = v[k] * dt;
      if (pf[k] > 0) {
        gen_e += pg[k] * h;
        fuel_e += pf[k] * h;
      }
      if (mode[k] == 0) {
        cd_m += d;
        cd_batt += pb[k] * h;
        cd_fuel += pf[k] * h;
      } else {
        if (first_cs < 0) first_cs = static_cast<long>(k);
        cs_m += d;
        cs_batt += pb[k] * h;
        cs_fuel += pf[k] * h;
      }
    }
    const double cd_km = cd_m / 1000.0, cs_km = cs_m / 1000.0;
    const hevsim::Json null;
    auto per_km = [&](double kwh, double km) { return km > 0 ? hevsim::Json(kwh * 1000.0 / km) : null; };

    hevsim::Json j = hevsim::Json::object();
    j["distance_km"] = cd_km + cs_km;
    j["cd_range_km"] = cd_km;
    j["cd_range_mi"] = cd_km / kKmPerMile;
    j["cd_battery_dc_kwh"] = cd_batt;
    j["cd_dc_wh_per_km"] = per_km(cd_batt, cd_km);
    j["cd_ac_wh_per_km"] = per_km(cd_batt / p_.charger_efficiency, cd_km);
    j["cd_fuel_wh_per_km"] = per_km(cd_fuel, cd_km);
    j["charger_efficiency"] = p_.charger_efficiency;
    j["cs_reached"] = first_cs >= 0;
    j["cs_distance_km"] = cs_km;
    j["cs_entry_soc_pct"] = first_cs < 0 ? null : hevsim::Json(first_cs == 0 ? soc0 : soc[static_cast<std::size_t>(first_cs) - 1]);
    j["cs_final_soc_pct"] = first_cs < 0 ? null : hevsim::Json(soc[n - 1]);
    j["cs_fuel_kwh"] = cs_fuel;
    j["cs_battery_net_dc_kwh"] = cs_batt;
    const double eta = fuel_e > 0 ? gen_e / fuel_e : 0.0;
    j["genset_average_efficiency"] = fuel_e > 0 ? hevsim::Json(eta) : null;
    j["cs_fuel_wh_per_km"] = per_km(cs_fuel, cs_km);
    const double cs_fuel_corr = eta > 0 ? cs_fuel + cs_batt / eta : cs_fuel;
    j["cs_fuel_corrected_kwh"] = cs_fuel_corr;
    j["cs_fuel_corrected_wh_per_km"] = per_km(cs_fuel_corr, cs_km);
    j["cs_correction_method"] =
        "net CS battery DC energy divided by the run's average gen-set electric/fuel efficiency, added to CS fuel";

    const UfCurve& curve = p_.uf_curve == "mdiuf" ? kMdiuf : kFuf;
    const double uf = utility_factor(curve, cd_km / kKmPerMile);
    j["uf_curve"] = p_.uf_curve;
    j["uf_nd_mi"] = curve.nd_mi;
    j["utility_factor"] = uf;
    // Why null without CS: the CS consumption is unknown, so eq. (17) cannot be evaluated.
    if (first_cs >= 0 && cs_km > 0) {
      const double cd_fuel_wpk = cd_km > 0 ? cd_fuel * 1000.0 / cd_km : 0.0;
      const double cd_ac_wpk = cd_km > 0 ? cd_batt / p_.charger_efficiency * 1000.0 / cd_km : 0.0;
      const double cs_fuel_wpk = cs_fuel_corr * 1000.0 / cs_km;
      const double fuel_uf = cd_fuel_wpk * uf + cs_fuel_wpk * (1.0 - uf);
      const double ac_uf = cd_ac_wpk * uf + 0.0 * (1.0 - uf);
      j["uf_weighted_fuel_wh_per_km"] = fuel_uf;
      j["uf_weighted_ac_wh_per_km"] = ac_uf;
      j["uf_weighted_total_wh_per_km"] = fuel_uf + ac_uf;
    } else {
      j["uf_weighted_fuel_wh_per_km"] = null;
      j["uf_weighted_ac_wh_per_km"] = null;
      j["uf_weighted_total_wh_per_km"] = null;
    }
    return j;
  }

private:
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Report, SaeJ1711, "report.sae_j1711", "SAE J1711 CD/CS energy consumption with SAE J2841 utility factor (eq. 17)")
