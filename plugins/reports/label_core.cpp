// See label_core.hpp for the equations and their sources.
#include "label_core.hpp"

#include <algorithm>

namespace hevsim::label {

namespace {
// FASTSim 2.1.5's resources/longparams.json 'LD_FE_Adj_Coef' (EPA's derived five-cycle coefficients,
// "determined by the Administrator" in 40 CFR 600.210-12; FASTSim takes 2017 for model years from 2017).
const Coefficients k2008{"2008", 0.003259, 1.1805, 0.001376, 1.3466};
const Coefficients k2017{"2017", 0.004091, 1.1601, 0.003191, 1.2945};
}  // namespace

const Coefficients& coefficients(const std::string& name) { return name == "2008" ? k2008 : k2017; }

double adjust(double fe, double intercept, double slope) { return 1.0 / (intercept + slope / fe); }

double adjust_electric(double fe, double intercept, double slope) {
  return std::max(adjust(fe, intercept, slope), kElectricFloor * fe);
}

double l_per_100km(double mpg) { return 100.0 * kLitrePerGallon / kKmPerMile / mpg; }

double gallons(double kwh, double lhv_mj_per_kg, double kg_per_l) {
  return kwh * 3.6 / lhv_mj_per_kg / kg_per_l / kLitrePerGallon;
}

}  // namespace hevsim::label
