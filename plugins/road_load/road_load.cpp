// vehicle.road_load: the longitudinal road-load model of the reference study, eq. (1)-(3):
//   m_i dv/dt = F_tr - m g sin(alpha) - 1/2 rho CdA v^2 - m g Crr,   m_i = m * i.
// Discretisation (docs/metrics.md): speed is linear between samples; over interval k
//   v = (v_k + v_k+1) / 2,  a = (v_k+1 - v_k) / dt,
//   F_k = m_i a + m g sin(alpha_k) + 1/2 rho CdA v^2 + m g Crr [v > 0],  P_k = F_k v.
#include <hevsim/plugin.hpp>

#include <cmath>

namespace {

class RoadLoad final : public hevsim::Vehicle {
public:
  struct Params {
    double mass_kg, rotating_inertia_factor, cd_a_m2, crr, air_density_kg_m3, gravity_m_s2;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("mass_kg", &Params::mass_kg, "kg", "Vehicle mass m (the paper: 2100 kg curb, 2800 kg test mass).").gt(0).le(100000);
    s.number("rotating_inertia_factor", &Params::rotating_inertia_factor, "",
             "Factor i in m_i = m i (eq. 2) for rotating parts.")
        .def(1.0).ge(1.0).le(2.0)
        .reason("The paper gives no value; 1.0 leaves rotating inertia out, as a pure road-load trace does.");
    s.number("cd_a_m2", &Params::cd_a_m2, "m^2", "Drag coefficient times frontal area (the paper: 0.75).").gt(0).le(20);
    s.number("crr", &Params::crr, "", "Rolling resistance coefficient (the paper: 0.009).").ge(0).le(0.1);
    s.number("air_density_kg_m3", &Params::air_density_kg_m3, "kg/m^3", "Air density rho.").def(1.2).gt(0).le(2)
        .reason("Not given by the paper; 1.2 kg/m^3 is dry air near 20 C at sea level.");
    s.number("gravity_m_s2", &Params::gravity_m_s2, "m/s^2", "Gravitational acceleration g.").def(9.81).gt(0).le(20);
    return s;
  }
  RoadLoad(const Params& p, hevsim::Context&) : p_(p) {}

  hevsim::Demand demand(const hevsim::CycleTrace& tr, double dt) const override {
    hevsim::Demand d;
    const std::size_t n = tr.size() < 2 ? 0 : tr.size() - 1;
    d.speed_mps.resize(n);
    d.accel_mps2.resize(n);
    d.wheel_force_n.resize(n);
    d.wheel_power_kw.resize(n);
    const double mi = p_.mass_kg * p_.rotating_inertia_factor;
    const double mg = p_.mass_kg * p_.gravity_m_s2;
    const double aero = 0.5 * p_.air_density_kg_m3 * p_.cd_a_m2;
    for (std::size_t k = 0; k < n; ++k) {
      const double v = 0.5 * (tr.speed_mps[k] + tr.speed_mps[k + 1]);
      const double a = (tr.speed_mps[k + 1] - tr.speed_mps[k]) / dt;
      const double alpha = 0.5 * (tr.grade_rad[k] + tr.grade_rad[k + 1]);
      const double grade = alpha == 0.0 ? 0.0 : mg * std::sin(alpha);  // Why the test: most traces are flat
      const double f = mi * a + grade + aero * v * v + (v > 0 ? mg * p_.crr : 0.0);
      d.speed_mps[k] = v;
      d.accel_mps2[k] = a;
      d.wheel_force_n[k] = f;
      d.wheel_power_kw[k] = f * v / 1000.0;
    }
    return d;
  }
  double mass_kg() const override { return p_.mass_kg; }

private:
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Vehicle, RoadLoad, "vehicle.road_load", "Road-load model, eq. (1)-(3): inertia, grade, aero drag, rolling resistance")
