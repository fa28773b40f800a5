// report.fuel_economy: the trip's fuel as mass, volume, L/100 km and US mpg. Summary key "fuel".
//   m [g] = E_fuel [kJ] / LHV [kJ/g],  V [L] = m / (1000 rho),  L/100 km = 100 V / d [km]
//   mpg (US) = (d / 1.609344 km/mi) / (V / 3.785411784 L/gal)
// E_fuel is the run's energy.fuel_kwh (LHV basis, 3600 kJ per kWh); d is cycle.distance_km.
// LHV and rho are the run's fuel (RunTotals: the scenario's `fuel:` section, else the engine's heating
// value); a value the report sets itself must agree with it (a plant-check error otherwise), so one
// summary holds one fuel mass.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <hevsim/text.hpp>

namespace {

constexpr double kKmPerMile = 1.609344, kLitrePerUsGallon = 3.785411784;

bool differ(double a, double b) { return std::fabs(a - b) > 1e-9 * std::max(std::fabs(a), std::fabs(b)); }

class FuelEconomy final : public hevsim::Report {
 public:
  struct Params {
    std::optional<double> fuel_lhv_mj_per_kg, fuel_density_kg_per_l;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.optional_number("fuel_lhv_mj_per_kg", &Params::fuel_lhv_mj_per_kg, "MJ/kg",
                      "Fuel lower heating value (= kJ/g); left out: the run's fuel (fuel: section or the engine's). "
                      "Given, it must equal the run's.")
        .gt(0)
        .le(150);
    s.optional_number("fuel_density_kg_per_l", &Params::fuel_density_kg_per_l, "kg/L",
                      "Fuel density for volumes; left out: fuel.density_kg_per_l (volumes null without either). "
                      "Given, it must equal fuel.density_kg_per_l where that is set.")
        .gt(0)
        .le(2);
    return s;
  }
  FuelEconomy(const Params& p, hevsim::Context&) : p_(p) {}
  std::string key() const override { return "fuel"; }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    // Why errors: two heating values give one summary two fuel masses (the engine's and this one).
    if (p_.fuel_lhv_mj_per_kg && plan.fuel_lhv_mj_per_kg > 0 && differ(*p_.fuel_lhv_mj_per_kg, plan.fuel_lhv_mj_per_kg))
      report.error("fuel_lhv_mj_per_kg",
                   "differs from the run's fuel (" + hevsim::format_number(plan.fuel_lhv_mj_per_kg) +
                       " MJ/kg, the fuel: section or the powertrain's engine); leave it out (got " +
                       hevsim::format_number(*p_.fuel_lhv_mj_per_kg) + ")");
    if (p_.fuel_density_kg_per_l && plan.fuel_density_kg_per_l > 0 &&
        differ(*p_.fuel_density_kg_per_l, plan.fuel_density_kg_per_l))
      report.error("fuel_density_kg_per_l",
                   "differs from fuel.density_kg_per_l (" + hevsim::format_number(plan.fuel_density_kg_per_l) +
                       " kg/L); leave it out (got " + hevsim::format_number(*p_.fuel_density_kg_per_l) + ")");
  }

  hevsim::Json compute(const hevsim::RunRecord& run) const override {
    if (!run.totals || !run.totals->powertrain)
      throw hevsim::RuntimeError("report.fuel_economy: the run has no energy.fuel_kwh (a powertrain run is needed)");
    const hevsim::RunTotals& t = *run.totals;
    const double lhv = p_.fuel_lhv_mj_per_kg ? *p_.fuel_lhv_mj_per_kg : t.fuel_lhv_mj_per_kg;
    const double rho = p_.fuel_density_kg_per_l ? *p_.fuel_density_kg_per_l : t.fuel_density_kg_per_l;
    if (!(lhv > 0) && t.fuel_kwh > 0)
      throw hevsim::RuntimeError(
          "report.fuel_economy: the run burns fuel but names no heating value (no fuel.lhv_mj_per_kg, no engine "
          "heating value); give fuel: {lhv_mj_per_kg: ...}");
    const hevsim::Json null;
    const double g = lhv > 0 ? t.fuel_kwh * 3600.0 / lhv : 0.0;
    const bool vol = rho > 0;
    const double litres = vol ? g / 1000.0 / rho : 0.0;
    const double km = t.distance_km;
    hevsim::Json j = hevsim::Json::object();
    j["fuel_g"] = g;
    j["fuel_l"] = vol ? hevsim::Json(litres) : null;
    j["distance_km"] = km;
    j["l_per_100km"] = vol && km > 0 ? hevsim::Json(100.0 * litres / km) : null;
    j["mpg_us"] = vol && litres > 0 ? hevsim::Json((km / kKmPerMile) / (litres / kLitrePerUsGallon)) : null;
    j["g_per_km"] = km > 0 ? hevsim::Json(g / km) : null;
    j["fuel_lhv_mj_per_kg"] = lhv > 0 ? hevsim::Json(lhv) : null;
    j["fuel_density_kg_per_l"] = vol ? hevsim::Json(rho) : null;
    return j;
  }

 private:
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Report, FuelEconomy, "report.fuel_economy", "Fuel mass, volume, L/100 km and US mpg of the trip")
