#pragma once
// Window-sticker (EPA label) arithmetic of procedure.epa_label; plugin-internal, unit-tested apart.
// Equations and sources (docs/procedures.md):
//   derived five-cycle fuel economy (40 CFR 600.210-12(a)(2), (b)(2)):
//     FE_adj = 1 / (intercept + slope / FE),  city and highway each with their own coefficients;
//   electric vehicles: the same mapping on miles per gallon equivalent (EPA's 33.705 kWh per
//     gallon), but never below 0.7 FE (EPA's 0.7 factor; FASTSim's max_epa_adj = 0.3);
//   combined: 55 % city, 45 % highway by distance: 1 / FE_comb = 0.55 / FE_city + 0.45 / FE_hwy;
//   L/100 km = 235.2145833 / mpg (100 x 3.785411784 L/gal / 1.609344 km/mi).
#include <string>

namespace hevsim::label {

constexpr double kKmPerMile = 1.609344, kLitrePerGallon = 3.785411784;
constexpr double kKwhPerGge = 33.705;  ///< kWh per gallon of gasoline equivalent (EPA; FASTSim: 33.7)
constexpr double kElectricFloor = 0.7;
constexpr double kCityShare = 0.55;

/// EPA's derived five-cycle coefficients (1/mpg = intercept + slope / mpg_unadjusted).
struct Coefficients {
  const char* name;
  double city_intercept, city_slope, highway_intercept, highway_slope;
};
/// "2008" or "2017" (anything else: 2017).
const Coefficients& coefficients(const std::string& name);

/// FE_adj = 1 / (intercept + slope / fe); fe > 0.
double adjust(double fe, double intercept, double slope);
/// The electric form: max(adjust(fe), 0.7 fe).
double adjust_electric(double fe, double intercept, double slope);
/// Litres per 100 km of `mpg` (US).
double l_per_100km(double mpg);
/// US gallons of fuel energy `kwh` (LHV basis) of a fuel with heating value `lhv_mj_per_kg` and
/// density `kg_per_l`.
double gallons(double kwh, double lhv_mj_per_kg, double kg_per_l);

}  // namespace hevsim::label
