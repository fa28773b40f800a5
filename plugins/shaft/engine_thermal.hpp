#pragma once
// The warm-up model of engine.curves (plugin-internal): one lumped thermal mass (block and coolant)
// at temperature T, after FASTSim's fuel-converter thermal model (NREL FASTSim, Apache-2.0:
// fastsim-2 rust/fastsim-core/src/thermal.rs SimDriveHot::set_fc_thermal_calcs and set_fc_power,
// vehicle_thermal.rs VehicleThermal::default; fastsim-3 FuelConverterThermal::solve). Per interval k
// of length dt, with the fuel power P_f (LHV, penalty applied) and the brake power P_b it gave:
//   heat into the mass   Q_in  = f (P_f - P_b)                       (f: heat_fraction, of the waste heat)
//   thermostat           o(T)  = clamp((T - T_open) / dT_open, 0, 1)
//   heat to ambient      Q_out = G (1 + o(T) (eps - 1)) (T - T_amb)  (G: conductance, eps: radiator effectiveness)
//   temperature          T_k+1 = T_k + dt (Q_in - Q_out) / C          (explicit Euler, Q at T_k, as FASTSim)
//   efficiency factor    e(T)  = max(e_min, 1 - exp(-(T - T_offset) / T_lag))   (FASTSim's exponential model)
//   fuel                 P_f   = P_warm / e(T_k)                     (interval k uses the temperature at its start)
// Simplifications of FASTSim, each a stated choice: the heat into the mass is a fixed share of the
// waste heat (FASTSim: a conductance to the adiabatic flame temperature, capped by a share); the
// conductance to ambient does not depend on the vehicle's speed (FASTSim: a sphere in cross-flow
// while moving). The penalty covers everything a cold engine burns more (friction, enrichment).
// The defaults are FASTSim's where they give a physical engine and stated otherwise (each
// parameter's reason): no test here starts cold, so none is calibrated (docs/validation.md).
#include <algorithm>
#include <cmath>
#include <hevsim/params.hpp>

namespace hevsim_shaft {

struct ThermalParams {
  double initial_temp_c = 22, ambient_temp_c = 22, heat_capacity_kj_per_k = 40, heat_fraction = 0.3,
         conductance_w_per_k = 20, thermostat_open_c = 85, thermostat_delta_c = 5, radiator_effectiveness = 40,
         efficiency_offset_c = 0, efficiency_lag_k = 12, efficiency_minimum = 0.2;
};

inline hevsim::Spec<ThermalParams> thermal_spec() {
  hevsim::Spec<ThermalParams> s;
  s.number("initial_temp_c", &ThermalParams::initial_temp_c, "degC", "Coolant (block) temperature at the start.")
      .def(22.0)
      .ge(-40)
      .le(130)
      .reason(
          "FASTSim's ThermalState default: a cold start at the 22 degC of an FTP test cell (20-30 degC); set "
          "it near the thermostat (about 90) for a hot start.");
  s.number("ambient_temp_c", &ThermalParams::ambient_temp_c, "degC", "Ambient (test cell) temperature.")
      .def(22.0)
      .ge(-40)
      .le(60)
      .reason("FASTSim's default ambient, inside the FTP's 20-30 degC.");
  s.number("heat_capacity_kj_per_k", &ThermalParams::heat_capacity_kj_per_k, "kJ/K",
           "Thermal capacitance of the coolant and the metal it warms first (C).")
      .def(40.0)
      .gt(0)
      .le(5000)
      .reason(
          "6 L of coolant (25 kJ/K) and the 15 kJ/K of metal around it that warm first: about 70 degC after 10 "
          "min of the UDDS, as real engines; FASTSim-2's 150 kJ/K (the whole engine as one mass) takes 40 min.");
  s.number("heat_fraction", &ThermalParams::heat_fraction, "",
           "Share of the waste heat (fuel - brake power) that goes into the coolant (f).")
      .def(0.3)
      .ge(0)
      .le(1)
      .reason(
          "Heywood, Internal Combustion Engine Fundamentals, table 12.1: an SI engine's coolant takes 17-26 % of "
          "the fuel energy, 23-36 % of the 72-75 % that is not brake work (FASTSim-2: about 0.2).");
  s.number("conductance_w_per_k", &ThermalParams::conductance_w_per_k, "W/K",
           "Heat conductance to ambient with the thermostat closed (G).")
      .def(20.0)
      .ge(0)
      .le(1e5)
      .reason(
          "A warm engine idling in a 22 degC cell stays warm with its thermostat closed: 0.3 x 6 kW of idle "
          "waste heat against 20 W/K x 68 K (FASTSim-2's 157 W/K would cool it to about 34 degC).");
  s.number("thermostat_open_c", &ThermalParams::thermostat_open_c, "degC", "Temperature where the thermostat opens.")
      .def(85.0)
      .ge(0)
      .le(150)
      .reason("FASTSim tstat_te_sto_deg_c = 85.");
  s.number("thermostat_delta_c", &ThermalParams::thermostat_delta_c, "degC",
           "Temperature rise from opening to fully open.")
      .def(5.0)
      .gt(0)
      .le(50)
      .reason("FASTSim tstat_te_delta_deg_c = 5.");
  s.number("radiator_effectiveness", &ThermalParams::radiator_effectiveness, "",
           "Conductance with the thermostat fully open over the closed one (eps).")
      .def(40.0)
      .ge(1)
      .le(1000)
      .reason(
          "800 W/K open: the radiator carries 0.3 x 70 kW of waste heat at 26 K above the thermostat, so the "
          "thermostat holds the temperature (FASTSim's rad_eps 5 on its 157 W/K: 785 W/K).");
  s.number("efficiency_offset_c", &ThermalParams::efficiency_offset_c, "degC",
           "Temperature at which the efficiency factor would be 0 (T_offset).")
      .def(0.0)
      .ge(-100)
      .le(100)
      .reason("FASTSim FCTempEffModelExponential::default offset = 0 degC.");
  s.number("efficiency_lag_k", &ThermalParams::efficiency_lag_k, "K", "Temperature scale of the warm-up (T_lag).")
      .def(12.0)
      .gt(0)
      .le(500)
      .reason(
          "e = 0.84 at 22 degC (19 % more fuel, in the range of cold-start penalties) and above 0.999 from 83 "
          "degC (no penalty when warm); FASTSim's default 25 K leaves 3 % on a fully warm engine.");
  s.number("efficiency_minimum", &ThermalParams::efficiency_minimum, "", "Lowest efficiency factor (e_min).")
      .def(0.2)
      .gt(0)
      .le(1)
      .reason("FASTSim FCTempEffModelExponential::default minimum = 0.2.");
  return s;
}

/// The lumped thermal mass and its efficiency factor (equations above).
class EngineThermal {
 public:
  explicit EngineThermal(const ThermalParams& p) : p_(p), t_c_(p.initial_temp_c) {}
  void reset() { t_c_ = p_.initial_temp_c; }
  double temp_c() const { return t_c_; }
  /// e(T) at the present temperature.
  double efficiency_factor() const {
    return std::max(p_.efficiency_minimum, 1.0 - std::exp(-(t_c_ - p_.efficiency_offset_c) / p_.efficiency_lag_k));
  }
  void advance(double dt_s, double fuel_kw, double brake_kw) {
    const double open = std::clamp((t_c_ - p_.thermostat_open_c) / p_.thermostat_delta_c, 0.0, 1.0);
    const double q_in_kw = p_.heat_fraction * std::max(0.0, fuel_kw - brake_kw);
    const double g_kw_per_k = 1e-3 * p_.conductance_w_per_k * (1.0 + open * (p_.radiator_effectiveness - 1.0));
    const double q_out_kw = g_kw_per_k * (t_c_ - p_.ambient_temp_c);
    t_c_ += dt_s * (q_in_kw - q_out_kw) / p_.heat_capacity_kj_per_k;
  }

 private:
  ThermalParams p_;
  double t_c_;
};

}  // namespace hevsim_shaft
