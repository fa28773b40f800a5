// procedure.sae_j1634: the SAE J1634 (JUL2017 revision) multi-cycle range and energy consumption test
// (MCT) for a battery-electric vehicle, as 40 CFR 600.116-12(a) describes it:
//   UDDS1, HWFET1, UDDS2, the mid-test constant-speed cycle (CSC_M), UDDS3, HWFET2, UDDS4 and the
//   end-of-test constant-speed cycle (CSC_E), driven until the vehicle cannot follow the trace.
// Each segment is a run from rest (the key-off soaks between segments: the battery starts at the SOC
// the last one ended with, at rest); a constant-speed cycle is driven in phases of csc_phase_km (J1634
// allows several CSC phases, 40 CFR 600.116-12(a)(2)(iv)). The end of the test is the first interval
// whose trace miss (requested wheel power the powertrain could not deliver) exceeds
// end_of_test_miss_kw; the test stops there, wherever it is (the rest of that run is not counted).
// CSC_M spends up to mid_csc_share of the chemical energy estimated to be left after UDDS2 beyond
// what UDDS3 + HWFET2 + UDDS4 will need (taken as UDDS1 + HWFET1 + UDDS2's): a further phase only
// while its energy (the last phase's; before the first, HWFET1's per km) still fits.
// Figures (docs/procedures.md): the range (distance to the end of the test), the usable battery
// energy UBE (DC, terminal energy out until then), per segment and per cycle type the DC consumption
// (Wh/km), the cycle-type range UBE / EC_DC and the AC consumption (UBE's chemical energy / charger
// efficiency / range). J1634's K-weighting of the UDDS segments was not retrieved: the cycle types'
// consumptions are distance-weighted means of their segments (UNVERIFIED against the standard).
#include <cmath>
#include <hevsim/plugin.hpp>
#include <hevsim/text.hpp>
#include <map>

namespace {

using hevsim::Json;

constexpr double kMph = 0.44704;  // m/s

/// What a segment's rows give: the end of the test (if it is in this segment) and the sums before it.
class SegmentStream final : public hevsim::ReportStream {
 public:
  SegmentStream(std::size_t v, std::size_t miss, std::size_t b, std::size_t loss, std::size_t t, double dt, double lim)
      : v_(v), miss_(miss), b_(b), l_(loss), t_(t), dt_(dt), lim_(lim) {}
  void row(std::size_t, const double* x) override {
    if (lost) return;
    if (x[miss_] > lim_) {
      lost = true;
      lost_time_s = x[t_];
      return;
    }
    m += x[v_] * dt_;
    dc_kwh += x[b_] * dt_ / 3600.0;
    chem_kwh += (x[b_] + x[l_]) * dt_ / 3600.0;
  }
  bool lost = false;
  double lost_time_s = 0, m = 0, dc_kwh = 0, chem_kwh = 0;

 private:
  std::size_t v_, miss_, b_, l_, t_;
  double dt_, lim_;
};

class SaeJ1634 final : public hevsim::Procedure {
 public:
  struct Params {
    double csc_speed_mph, csc_accel_mps2, csc_phase_km, mid_csc_share, end_of_test_miss_kw, charger_efficiency;
    int max_csc_phases;
  };
  static hevsim::Spec<Params> spec();
  SaeJ1634(const Params& p, hevsim::Context& ctx) : p_(p) {
    for (const char* c : {"udds", "hwfet"}) {
      hevsim::Value sec = hevsim::Value::map({});
      sec.set("type", hevsim::Value::scalar("cycle.standard", {}));
      sec.set("name", hevsim::Value::scalar(c, {}, true));
      traces_.push_back(ctx.create<hevsim::Cycle>(sec)->trace());
    }
    traces_.push_back(csc());
  }
  bool uses_scenario_cycle() const override { return false; }
  std::size_t max_runs() const override { return 6 + 2 * static_cast<std::size_t>(p_.max_csc_phases); }

  void check_plant(const hevsim::Plan& plan, hevsim::PlantReport& report) const override {
    if (!plan.battery || !plan.powertrain || plan.powertrain->fuel_lhv_mj_per_kg() > 0)
      report.error("type", "SAE J1634 is a battery-electric vehicle's test (powertrain.bev with a battery)");
  }

  std::unique_ptr<hevsim::ReportStream> open(const hevsim::RunStart& run) const override {
    const auto& c = *run.columns;
    auto find = [&](const char* n) {
      for (std::size_t i = 0; i < c.size(); ++i)
        if (c[i] == n) return i;
      throw hevsim::RuntimeError(std::string("procedure.sae_j1634: the run has no column '") + n + "'");
    };
    return std::make_unique<SegmentStream>(find("speed_mps"), find("trace_miss_kw"), find("battery_kw"),
                                           find("battery_loss_kw"), find("time_s"), run.dt_s, p_.end_of_test_miss_kw);
  }

  bool next(const hevsim::Plan& plant, const std::vector<hevsim::RunRecord>& done,
            hevsim::ProcedureRun& out) const override;
  Json compute(const std::vector<hevsim::RunRecord>& runs) const override;

 private:
  static const SegmentStream& seg(const hevsim::RunRecord& r) { return *static_cast<const SegmentStream*>(r.stream); }
  /// A constant-speed phase: up to csc_speed at csc_accel, held for csc_phase_km (ramps included), down.
  hevsim::CycleTrace csc() const;
  bool ask(hevsim::ProcedureRun& out, const char* phase, int n, std::size_t trace) const {
    out.label = std::string(phase) + "_" + std::to_string(n);
    out.phase = phase;
    out.trace = traces_[trace];
    return true;
  }
  Params p_;
  std::vector<hevsim::CycleTrace> traces_;  // udds, hwfet, csc
};

hevsim::Spec<SaeJ1634::Params> SaeJ1634::spec() {
  hevsim::Spec<Params> s;
  s.number("csc_speed_mph", &Params::csc_speed_mph, "mph", "Speed of the constant-speed cycles.")
      .def(65)
      .gt(0)
      .le(100)
      .reason(
          "J1634's constant-speed cycle is driven at 65 mph in its public descriptions (UNVERIFIED: the text "
          "was not read).");
  s.number("csc_accel_mps2", &Params::csc_accel_mps2, "m/s^2", "Acceleration and deceleration of a CSC phase.")
      .def(0.5)
      .gt(0)
      .le(5)
      .reason(
          "Not in the sources read; 0-65 mph in 58 s, gentle enough that the paper's 2800 kg car on its 100 kW motor "
          "follows it (at 1.0 m/s^2 the motor's limit misses the trace at 26 m/s, which would end the test early).");
  s.number("csc_phase_km", &Params::csc_phase_km, "km", "Distance of one constant-speed phase (ramps included).")
      .def(10)
      .gt(1)
      .le(1000)
      .reason(
          "J1634 allows several CSC phases; 10 km keeps CSC_M within about one phase's energy of its target and "
          "the run where the trace is lost short.");
  s.number("mid_csc_share", &Params::mid_csc_share, "",
           "Share of the energy estimated to be left after UDDS2, beyond what UDDS3 + HWFET2 + UDDS4 need, that "
           "CSC_M spends (the rest is the end-of-test CSC's).")
      .def(0.8)
      .ge(0)
      .le(1)
      .reason(
          "J1634 sizes CSC_M so that the last UDDS and HWFET cycles run near the end of charge; 0.8 is this "
          "project's choice.");
  s.number("end_of_test_miss_kw", &Params::end_of_test_miss_kw, "kW",
           "The test ends at the first interval whose trace miss exceeds this.")
      .def(1.0)
      .gt(0)
      .le(1000)
      .reason(
          "J1634 ends when the vehicle cannot keep the trace within its speed tolerance; a quasi-static model "
          "keeps the speed and books the power it cannot deliver as trace miss: 1 kW is well above round-off "
          "and well below what an empty battery refuses.");
  s.number("charger_efficiency", &Params::charger_efficiency, "", "Wall (AC) to battery chemical energy.")
      .def(0.83)
      .gt(0)
      .le(1)
      .reason("The paper's 83 % (section 2.5), as report.sae_j1711's; J1634 measures the AC recharge instead.");
  s.integer("max_csc_phases", &Params::max_csc_phases, "", "The most phases of each constant-speed cycle.")
      .def(100)
      .ge(1)
      .le(1000)
      .reason("A bound (1000 km at the default phase length); a test that reaches it ends with a warning.");
  return s;
}

hevsim::CycleTrace SaeJ1634::csc() const {
  hevsim::CycleTrace t;
  t.name = "csc";
  const double v = p_.csc_speed_mph * kMph, a = p_.csc_accel_mps2, ramp_s = v / a;
  const double hold_s = std::max(0.0, (p_.csc_phase_km * 1000.0 - v * ramp_s) / v);  // the two ramps: v * ramp_s
  const double total = 2 * ramp_s + hold_s;
  for (double time = 0;; time += 1.0) {
    const double tt = std::min(time, std::ceil(total));
    const double speed = tt < ramp_s            ? a * tt
                         : tt < ramp_s + hold_s ? v
                                                : std::max(0.0, v - a * (tt - ramp_s - hold_s));
    t.time_s.push_back(tt);
    t.speed_mps.push_back(speed);
    t.grade_rad.push_back(0.0);
    if (tt >= std::ceil(total)) break;
  }
  t.parts.push_back({"csc", 0});
  return t;
}

bool SaeJ1634::next(const hevsim::Plan& plant, const std::vector<hevsim::RunRecord>& done,
                    hevsim::ProcedureRun& out) const {
  int n_udds = 0, n_hwfet = 0, n_m = 0, n_e = 0;
  double first3 = 0, mid = 0, last_m = 0, hwfet1_per_km = 0;
  for (const auto& r : done) {
    if (seg(r).lost) return false;  // the end of the test
    n_udds += r.phase == "udds";
    n_hwfet += r.phase == "hwfet";
    n_m += r.phase == "csc_m";
    n_e += r.phase == "csc_e";
    if (r.label == "hwfet_1" && r.totals->distance_km > 0)
      hwfet1_per_km = r.totals->battery_chemical_out_kwh / r.totals->distance_km;
    if (r.phase == "csc_m") {
      mid += r.totals->battery_chemical_out_kwh;
      last_m = r.totals->battery_chemical_out_kwh;
    } else if (n_udds + n_hwfet <= 3 && n_m == 0)
      first3 += r.totals->battery_chemical_out_kwh;
  }
  if (n_udds == 0) return ask(out, "udds", 1, 0);
  if (n_udds == 1 && n_hwfet == 0) return ask(out, "hwfet", 1, 1);
  if (n_udds == 1) return ask(out, "udds", 2, 0);
  if (n_udds == 2) {
    // CSC_M: its target from the energy left after UDDS2 (chemical, above 0 % SOC).
    double soc2 = 0;
    for (const auto& r : done)
      if (r.label == "udds_2") soc2 = r.totals->soc_final_pct;
    const double left = plant.battery ? plant.battery->capacity_kwh() * soc2 / 100.0 : 0.0;
    const double target = p_.mid_csc_share * std::max(0.0, left - first3);
    // The next phase only if its energy (the last phase's; before the first, HWFET1's per km) still fits.
    const double next_kwh = n_m > 0 ? last_m : hwfet1_per_km * p_.csc_phase_km;
    if (mid + next_kwh <= target && n_m < p_.max_csc_phases) return ask(out, "csc_m", n_m + 1, 2);
    return ask(out, "udds", 3, 0);
  }
  if (n_udds == 3 && n_hwfet == 1) return ask(out, "hwfet", 2, 1);
  if (n_udds == 3) return ask(out, "udds", 4, 0);
  if (n_e < p_.max_csc_phases) return ask(out, "csc_e", n_e + 1, 2);
  return false;
}

Json SaeJ1634::compute(const std::vector<hevsim::RunRecord>& runs) const {
  Json j = Json::object(), segs = Json::array(), warnings = Json::array();
  j["revision"] = "SAE J1634 JUL2017 multi-cycle test (MCT), as 40 CFR 600.116-12(a) describes it";
  double m = 0, dc = 0, chem = 0;
  std::map<std::string, std::pair<double, double>> by_type;  // phase -> (m, dc kWh)
  bool lost = false;
  std::string where;
  for (const auto& r : runs) {
    const SegmentStream& s = seg(r);
    m += s.m;
    dc += s.dc_kwh;
    chem += s.chem_kwh;
    by_type[r.phase].first += s.m;
    by_type[r.phase].second += s.dc_kwh;
    Json x = Json::object();
    x["label"] = r.label;
    x["distance_km"] = s.m / 1000.0;
    x["dc_kwh"] = s.dc_kwh;
    x["dc_wh_per_km"] = s.m > 0 ? Json(s.dc_kwh * 1e6 / s.m) : Json();
    x["trace_lost_at_s"] = s.lost ? Json(s.lost_time_s) : Json();
    segs.push_back(x);
    if (s.lost && !lost) where = r.label + " at " + hevsim::format_number(s.lost_time_s) + " s";
    lost = lost || s.lost;
  }
  j["segments"] = segs;
  j["end_of_test"] = lost ? Json(where) : Json();
  if (!lost)
    warnings.push_back("the test ended after max_csc_phases without losing the trace: the range is a lower bound");
  j["range_km"] = m / 1000.0;
  j["range_mi"] = m / 1609.344;
  j["ube_kwh"] = dc;
  j["ube_chemical_kwh"] = chem;
  j["ac_recharge_kwh"] = chem / p_.charger_efficiency;
  for (const char* type : {"udds", "hwfet"}) {
    const auto& t = by_type[type];
    Json c = Json::object();
    const double ec = t.first > 0 ? t.second * 1e6 / t.first : 0.0;  // Wh/km
    c["dc_wh_per_km"] = ec > 0 ? Json(ec) : Json();
    const double range_km = ec > 0 ? dc * 1000.0 / ec : 0.0;
    c["range_km"] = ec > 0 ? Json(range_km) : Json();
    c["ac_wh_per_km"] = ec > 0 ? Json(chem / p_.charger_efficiency * 1000.0 / range_km) : Json();
    j[type] = c;
  }
  j["warnings"] = warnings;
  return j;
}

}  // namespace

HEVSIM_PLUGIN(hevsim::Procedure, SaeJ1634, "procedure.sae_j1634",
              "SAE J1634 (JUL2017) multi-cycle range test of a battery-electric vehicle: UDDS and HWFET segments and "
              "constant-speed phases until the trace is lost; range, DC and AC consumption")
