// report.fuel_economy: the trip's fuel as mass, volume, L/100 km and US mpg. Summary key "fuel".
//   m [g] = E_fuel [kJ] / LHV [kJ/g],  V [L] = m / (1000 rho),  L/100 km = 100 V / d [km]
//   mpg (US) = (d / 1.609344 km/mi) / (V / 3.785411784 L/gal)
// E_fuel is the run's energy.fuel_kwh (LHV basis, 3600 kJ per kWh); d is cycle.distance_km.
#include <hevsim/plugin.hpp>

namespace {

constexpr double kKmPerMile = 1.609344, kLitrePerUsGallon = 3.785411784;

class FuelEconomy final : public hevsim::Report {
 public:
  struct Params {
    double fuel_lhv_mj_per_kg, fuel_density_kg_per_l;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("fuel_lhv_mj_per_kg", &Params::fuel_lhv_mj_per_kg, "MJ/kg",
             "Fuel lower heating value (= kJ/g); the engine's.")
        .def(42.5)
        .gt(0)
        .le(150)
        .reason(
            "The shipped gasoline-engine example's value (parallel_hev_example/MODEL.md: 42.5 MJ/kg); set the engine's "
            "own.");
    s.number("fuel_density_kg_per_l", &Params::fuel_density_kg_per_l, "kg/L", "Fuel density for volumes.")
        .def(0.745)
        .gt(0)
        .le(2)
        .reason("Gasoline (E0) at 15 degC, 0.72-0.77 kg/L (EN 228 range); diesel is about 0.83.");
    return s;
  }
  FuelEconomy(const Params& p, hevsim::Context&) : p_(p) {}
  std::string key() const override { return "fuel"; }
  hevsim::Json compute(const hevsim::RunRecord& run) const override {
    if (!run.totals || !run.totals->powertrain)
      throw hevsim::RuntimeError("report.fuel_economy: the run has no energy.fuel_kwh (a powertrain run is needed)");
    const double g = run.totals->fuel_kwh * 3600.0 / p_.fuel_lhv_mj_per_kg;
    const double litres = g / 1000.0 / p_.fuel_density_kg_per_l;
    const double km = run.totals->distance_km;
    hevsim::Json j = hevsim::Json::object();
    j["fuel_g"] = g;
    j["fuel_l"] = litres;
    j["distance_km"] = km;
    const hevsim::Json null;
    j["l_per_100km"] = km > 0 ? hevsim::Json(100.0 * litres / km) : null;
    j["mpg_us"] = litres > 0 ? hevsim::Json((km / kKmPerMile) / (litres / kLitrePerUsGallon)) : null;
    j["g_per_km"] = km > 0 ? hevsim::Json(g / km) : null;
    j["fuel_lhv_mj_per_kg"] = p_.fuel_lhv_mj_per_kg;
    j["fuel_density_kg_per_l"] = p_.fuel_density_kg_per_l;
    return j;
  }

 private:
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Report, FuelEconomy, "report.fuel_economy", "Fuel mass, volume, L/100 km and US mpg of the trip")
