// vehicle.road_load: the longitudinal road-load model of the reference study, eq. (1)-(3):
//   m_i dv/dt = F_tr - m g sin(alpha) - 1/2 rho CdA v^2 - m g Crr,   m_i = m * i.
// The resistance is written as the coast-down polynomial F_road(v) = A + B v + C v^2 (A only
// while moving). Given CdA and Crr (the paper's form): A = m g Crr, B = 0, C = 1/2 rho CdA.
// Given `coefficients:` (A/B/C, e.g. the EPA test car list's target coefficients) they are used
// as given; the equivalent CdA = 2 C / rho and Crr = A / (m g) are reported (summary.json).
// EPA units: 1 lbf = 4.4482216152605 N, 1 mph = 0.44704 m/s, so
//   A[N] = 4.4482216152605 A[lbf],  B[N/(m/s)] = B[lbf/mph] 4.4482216152605 / 0.44704,
//   C[N/(m/s)^2] = C[lbf/mph^2] 4.4482216152605 / 0.44704^2.
// Discretisation (docs/metrics.md): speed is linear between samples; over interval k
//   v = (v_k + v_k+1) / 2,  a = (v_k+1 - v_k) / dt,
//   F_k = m_i a + m g sin(alpha_k) + C v^2 + B v + A [v > 0],  P_k = F_k v.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <optional>

namespace {

constexpr double kNewtonPerLbf = 4.4482216152605;  // exact by definition (avoirdupois pound, standard gravity)
constexpr double kMpsPerMph = 0.44704;             // exact by definition

class RoadLoad final : public hevsim::Vehicle {
 public:
  struct Coefficients {
    std::string units;
    std::optional<double> a_n, b_n_per_mps, c_n_per_mps2, a_lbf, b_lbf_per_mph, c_lbf_per_mph2;
  };
  struct Params {
    double mass_kg, rotating_inertia_factor;
    std::optional<double> cd_a_m2, crr;
    std::optional<Coefficients> coefficients;
    double air_density_kg_m3, gravity_m_s2;
  };
  static hevsim::Spec<Coefficients> coefficients_spec() {
    hevsim::Spec<Coefficients> s;
    s.choice("units", &Coefficients::units, {"si", "epa_lbf_mph"},
             "si: a_n, b_n_per_mps, c_n_per_mps2; epa_lbf_mph: a_lbf, b_lbf_per_mph, c_lbf_per_mph2 (the EPA test car "
             "list's units; converted with 1 lbf = 4.4482216152605 N, 1 mph = 0.44704 m/s).")
        .def("si");
    s.optional_number("a_n", &Coefficients::a_n, "N", "A: speed-independent resistance (applied while moving).")
        .ge(0)
        .le(1e5);
    s.optional_number("b_n_per_mps", &Coefficients::b_n_per_mps, "N/(m/s)", "B: resistance per unit speed.")
        .ge(-1e4)
        .le(1e4);
    s.optional_number("c_n_per_mps2", &Coefficients::c_n_per_mps2, "N/(m/s)^2", "C: resistance per unit speed squared.")
        .ge(0)
        .le(1e3);
    s.optional_number("a_lbf", &Coefficients::a_lbf, "lbf", "A in EPA units (Target Coef A).").ge(0).le(2e4);
    s.optional_number("b_lbf_per_mph", &Coefficients::b_lbf_per_mph, "lbf/mph", "B in EPA units (Target Coef B).")
        .ge(-1e3)
        .le(1e3);
    s.optional_number("c_lbf_per_mph2", &Coefficients::c_lbf_per_mph2, "lbf/mph^2", "C in EPA units (Target Coef C).")
        .ge(0)
        .le(1e2);
    return s;
  }
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.number("mass_kg", &Params::mass_kg, "kg",
             "Vehicle mass m (the paper: 2100 kg curb, 2800 kg test mass). It sets the inertia m_i a and grade terms; "
             "with coefficients, A/B/C are used as given (EPA targets already hold the test vehicle's own mass) and "
             "the reported equivalent Crr is A / (m g) with this mass.")
        .gt(0)
        .le(100000);
    s.number("rotating_inertia_factor", &Params::rotating_inertia_factor, "",
             "Factor i in m_i = m i (eq. 2) for rotating parts.")
        .def(1.0)
        .ge(1.0)
        .le(2.0)
        .reason("The paper gives no value; 1.0 leaves rotating inertia out, as a pure road-load trace does.");
    s.optional_number("cd_a_m2", &Params::cd_a_m2, "m^2",
                      "Drag coefficient times frontal area (the paper: 0.75). Give cd_a_m2 and crr, or coefficients.")
        .gt(0)
        .le(20);
    s.optional_number("crr", &Params::crr, "", "Rolling resistance coefficient (the paper: 0.009).").ge(0).le(0.1);
    s.group("coefficients", &Params::coefficients, coefficients_spec(),
            "Road-load coefficients F = A + B v + C v^2 instead of cd_a_m2 / crr (e.g. the EPA test car list's target "
            "coefficients, which are measured at the test vehicle's own mass: the inertia term stays m_i a with "
            "mass_kg). Reported as equivalent_cd_a_m2 = 2 C / rho and equivalent_crr = A / (m g).");
    s.number("air_density_kg_m3", &Params::air_density_kg_m3, "kg/m^3", "Air density rho.")
        .def(1.2)
        .gt(0)
        .le(2)
        .reason("Not given by the paper; 1.2 kg/m^3 is dry air near 20 C at sea level.");
    s.number("gravity_m_s2", &Params::gravity_m_s2, "m/s^2", "Gravitational acceleration g.").def(9.81).gt(0).le(20);
    s.rule([](const Params& p, hevsim::SpecChecker& out) { check_form(p, out); });
    return s;
  }

  static void check_form(const Params& p, hevsim::SpecChecker& out) {
    if (p.coefficients && (p.cd_a_m2 || p.crr)) {
      out.error("coefficients",
                std::string("give either coefficients (A, B, C) or cd_a_m2 and crr, not both (got coefficients and ") +
                    (p.cd_a_m2 && p.crr ? "cd_a_m2, crr"
                     : p.cd_a_m2        ? "cd_a_m2"
                                        : "crr") +
                    ")");
    }
    if (!p.coefficients) {
      if (!p.cd_a_m2 && !p.crr)
        out.error("cd_a_m2",
                  "missing road load: give cd_a_m2 and crr, or coefficients {a_n, b_n_per_mps, c_n_per_mps2}");
      else if (!p.cd_a_m2)
        out.error("cd_a_m2", "missing required key 'cd_a_m2' [m^2] (crr is given)");
      else if (!p.crr)
        out.error("crr", "missing required key 'crr' (cd_a_m2 is given)");
      return;
    }
    const Coefficients& c = *p.coefficients;
    const bool epa = c.units == "epa_lbf_mph";
    const char* const want[3] = {epa ? "a_lbf" : "a_n", epa ? "b_lbf_per_mph" : "b_n_per_mps",
                                 epa ? "c_lbf_per_mph2" : "c_n_per_mps2"};
    const char* const other[3] = {epa ? "a_n" : "a_lbf", epa ? "b_n_per_mps" : "b_lbf_per_mph",
                                  epa ? "c_n_per_mps2" : "c_lbf_per_mph2"};
    const std::optional<double> have[3] = {epa ? c.a_lbf : c.a_n, epa ? c.b_lbf_per_mph : c.b_n_per_mps,
                                           epa ? c.c_lbf_per_mph2 : c.c_n_per_mps2};
    const std::optional<double> wrong[3] = {epa ? c.a_n : c.a_lbf, epa ? c.b_n_per_mps : c.b_lbf_per_mph,
                                            epa ? c.c_n_per_mps2 : c.c_lbf_per_mph2};
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      if (wrong[i]) {
        out.error(std::string("coefficients.") + other[i], std::string("'") + other[i] +
                                                               "' is not in units: " + c.units + "; give " + want[i] +
                                                               (epa ? "" : " (or set units: epa_lbf_mph)"));
        ok = false;
      }
      if (!have[i]) {
        out.error("coefficients", std::string("missing required key '") + want[i] + "' for units: " + c.units);
        ok = false;
      }
    }
    if (!ok) return;
    const Abc f = to_si(c);
    // Why: EPA targets may have B < 0 (a curve-fit artefact); the force must still resist at every speed.
    if (f.b < 0 && f.b * f.b > 4.0 * f.a * f.c)
      out.error(std::string("coefficients.") + want[1],
                "A + B v + C v^2 would be negative at some speed (B^2 > 4 A C): not a road load (got " +
                    hevsim::format_number(*have[1]) + ")");
  }

  struct Abc {
    double a = 0, b = 0, c = 0;  // N, N/(m/s), N/(m/s)^2
  };
  static Abc to_si(const Coefficients& c) {
    if (c.units == "epa_lbf_mph")
      return {*c.a_lbf * kNewtonPerLbf, *c.b_lbf_per_mph * kNewtonPerLbf / kMpsPerMph,
              *c.c_lbf_per_mph2 * kNewtonPerLbf / (kMpsPerMph * kMpsPerMph)};
    return {*c.a_n, *c.b_n_per_mps, *c.c_n_per_mps2};
  }

  RoadLoad(const Params& p, hevsim::Context&) : p_(p) {
    if (p.coefficients) {
      abc_ = to_si(*p.coefficients);
    } else {
      // The same products as eq. (3), so the CdA/Crr form keeps its exact numbers.
      abc_.a = p.mass_kg * p.gravity_m_s2 * *p.crr;
      abc_.c = 0.5 * p.air_density_kg_m3 * *p.cd_a_m2;
    }
  }

  hevsim::Demand demand(const hevsim::CycleTrace& tr, double dt) const override {
    hevsim::Demand d;
    const std::size_t n = tr.size() < 2 ? 0 : tr.size() - 1;
    d.speed_mps.resize(n);
    d.accel_mps2.resize(n);
    d.wheel_force_n.resize(n);
    d.wheel_power_kw.resize(n);
    const double mi = p_.mass_kg * p_.rotating_inertia_factor;
    const double mg = p_.mass_kg * p_.gravity_m_s2;
    for (std::size_t k = 0; k < n; ++k) {
      const double v = 0.5 * (tr.speed_mps[k] + tr.speed_mps[k + 1]);
      const double a = (tr.speed_mps[k + 1] - tr.speed_mps[k]) / dt;
      const double alpha = 0.5 * (tr.grade_rad[k] + tr.grade_rad[k + 1]);
      const double grade = alpha == 0.0 ? 0.0 : mg * std::sin(alpha);  // Why the test: most traces are flat
      double f = mi * a + grade + abc_.c * v * v + (v > 0 ? abc_.a : 0.0);
      if (abc_.b != 0.0) f += abc_.b * v;  // Why the test: keeps the CdA/Crr form's sums bit for bit
      d.speed_mps[k] = v;
      d.accel_mps2[k] = a;
      d.wheel_force_n[k] = f;
      d.wheel_power_kw[k] = f * v / 1000.0;
    }
    return d;
  }
  double mass_kg() const override { return p_.mass_kg; }
  hevsim::Json summary() const override {
    hevsim::Json j = hevsim::Json::object();
    j["road_load_form"] = p_.coefficients ? "coefficients" : "cd_a_m2_crr";
    j["a_n"] = abc_.a;
    j["b_n_per_mps"] = abc_.b;
    j["c_n_per_mps2"] = abc_.c;
    j["a_lbf"] = abc_.a / kNewtonPerLbf;
    j["b_lbf_per_mph"] = abc_.b * kMpsPerMph / kNewtonPerLbf;
    j["c_lbf_per_mph2"] = abc_.c * kMpsPerMph * kMpsPerMph / kNewtonPerLbf;
    j["equivalent_cd_a_m2"] = 2.0 * abc_.c / p_.air_density_kg_m3;
    j["equivalent_crr"] = abc_.a / (p_.mass_kg * p_.gravity_m_s2);
    j["mass_kg"] = p_.mass_kg;
    j["rotating_inertia_factor"] = p_.rotating_inertia_factor;
    j["air_density_kg_m3"] = p_.air_density_kg_m3;
    j["gravity_m_s2"] = p_.gravity_m_s2;
    return j;
  }

 private:
  Params p_;
  Abc abc_;
};

}  // namespace

HEVSIM_PLUGIN(
    hevsim::Vehicle, RoadLoad, "vehicle.road_load",
    "Road-load model, eq. (1)-(3): inertia, grade, aero drag, rolling resistance (CdA/Crr or A/B/C coefficients)")
