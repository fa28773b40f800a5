// report.sae_j1711: CD/CS energy consumption (SAE J1711) weighted by the SAE J2841 utility factor
// (paper eq. 17), from the run's time series. Summary key "ec". Two methods, both reported:
//   ec.paper_trip_level  CD/CS split by the strategy's mode_cs, one UF at the CD distance
//                        (what the paper's Table 3 appears to use);
//   ec.cycle_by_cycle    J1711: per test cycle (the trace's parts), UF_i = UF(D_i) - UF(D_{i-1})
//                        for the CD cycles (transition included), the CS test weighted by
//                        1 - UF(D_n), the end of CD judged on each cycle's net energy change.
// `method` chooses which one fills the headline keys (j1711::headline_keys()) at the top of "ec".
// The arithmetic is in j1711_core.cpp; definitions and sources in docs/battery_strategy_ec.md.
#include <hevsim/plugin.hpp>

#include "j1711_core.hpp"

namespace {

namespace j1711 = hevsim::j1711;

class SaeJ1711 final : public hevsim::Report {
 public:
  struct Params {
    std::string method;
    std::string cycles_from;
    double charger_efficiency;
    std::string uf_curve;
    double soc_correction_efficiency;
    double cd_end_nec_pct;
    double cs_nec_tolerance_pct;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.choice("method", &Params::method, {"cycle_by_cycle", "paper_trip_level"},
             "Which method fills the headline keys of \"ec\" (both are reported under ec.<method>).")
        .def("cycle_by_cycle")
        .reason(
            "cycle_by_cycle is SAE J1711 as its public descriptions state it; the paper scenarios choose "
            "paper_trip_level, the paper's reading (docs/battery_strategy_ec.md).");
    s.choice("cycles_from", &Params::cycles_from, {"trace_parts", "whole_trip"},
             "cycle_by_cycle: the test cycles are the trace's parts (laps of a cycle.composite, the segments of "
             "cycle.standard eec) or the whole trip as one cycle.")
        .def("trace_parts")
        .reason(
            "J1711 weights per test cycle; the trace's parts are the cycles hevsim knows. whole_trip suits a "
            "one-lap CS test whose trace is split into segments.");
    s.number("charger_efficiency", &Params::charger_efficiency, "",
             "Wall (AC) to battery chemical energy efficiency: AC energy = chemical energy used / this.")
        .def(0.83)
        .gt(0)
        .le(1)
        .reason("Paper section 2.5: a charging efficiency of 83 % was used.");
    s.choice("uf_curve", &Params::uf_curve, {"fuf", "mdiuf"},
             "SAE J2841 curve: fleet UF (ND 399 mi) or multi-day individual UF (ND 400 mi).")
        .def("fuf")
        .reason(
            "The paper cites J2841 without naming the curve; the fleet UF is J2841's curve for fleet-average "
            "consumption.");
    s.number("soc_correction_efficiency", &Params::soc_correction_efficiency, "",
             "Energy-to-fuel efficiency of the SOC correction (fuel = chemical energy / this); 0: the run's "
             "sum(genset_elec_kw) / sum(fuel_kw) over intervals with fuel, an error where that column is absent.")
        .def(0.0)
        .ge(0)
        .le(1)
        .reason(
            "The measured gen-set average is the series PHEV's own conversion; other architectures have no "
            "such column and must state theirs. J1711-2023's standard S-factor was not available here.");
    s.number("cd_end_nec_pct", &Params::cd_end_nec_pct, "%",
             "cycle_by_cycle: a cycle with |NEC| <= this % of its fuel energy (of its positive tractive energy "
             "when it burns no fuel) is charge sustaining and ends the CD test.")
        .def(1.0)
        .gt(0)
        .le(100)
        .reason(
            "UNVERIFIED: J1711's end-of-test criterion (its section 3.9.1, named in 40 CFR 1066.501) was not "
            "retrieved; 1 % is J1711-2010's CS tolerance (next parameter), used here for the end of CD too.");
    s.number("cs_nec_tolerance_pct", &Params::cs_nec_tolerance_pct, "%",
             "cycle_by_cycle: the CS test counts only when its |NEC| <= this % of its fuel energy.")
        .def(1.0)
        .gt(0)
        .le(100)
        .reason(
            "SAE J1711-2010 required the CS NEC within 1 % of the fuel energy, per SAE paper 2026-01-0422's "
            "abstract (a secondary source; the standard's text was not read).");
    return s;
  }
  SaeJ1711(const Params& p, hevsim::Context&) : p_(p) {}

  std::string key() const override { return "ec"; }

  hevsim::Json compute(const hevsim::RunRecord& run) const override {
    if (!run.series) throw hevsim::RuntimeError("report.sae_j1711: the run has no time series");
    const auto& ts = *run.series;
    const char* need[] = {"mode_cs", "speed_mps", "battery_kw", "battery_loss_kw", "fuel_kw", "soc_pct"};
    for (const char* n : need)
      if (!ts.column(n))
        throw hevsim::RuntimeError(std::string("report.sae_j1711: the time series has no column '") + n +
                                   "' (a powertrain run with a battery and a strategy is needed)");
    j1711::TripView t;
    t.n = ts.rows();
    t.dt_s = run.dt_s;
    t.mode_cs = ts.column("mode_cs")->data();
    t.speed_mps = ts.column("speed_mps")->data();
    t.battery_kw = ts.column("battery_kw")->data();
    t.battery_loss_kw = ts.column("battery_loss_kw")->data();
    t.fuel_kw = ts.column("fuel_kw")->data();
    t.soc_pct = ts.column("soc_pct")->data();
    if (const auto* g = ts.column("genset_elec_kw")) t.genset_elec_kw = g->data();
    if (const auto* w = ts.column("wheel_power_kw")) t.wheel_power_kw = w->data();
    t.initial_soc_pct = t.n ? t.soc_pct[0] : 0.0;
    if (run.summary)
      if (const hevsim::Json* s0 = run.summary->find_path("soc.initial_pct")) t.initial_soc_pct = s0->number();
    std::vector<std::pair<std::string, std::size_t>> parts;
    if (run.trace && p_.cycles_from == "trace_parts")
      for (const auto& p : run.trace->parts) parts.emplace_back(p.label, p.first_sample);
    t.cycles = j1711::cycles_from_parts(parts, t.n);

    j1711::Settings s;
    s.charger_efficiency = p_.charger_efficiency;
    s.uf_curve = p_.uf_curve;
    s.soc_correction_efficiency = p_.soc_correction_efficiency;
    s.cd_end_nec_pct = p_.cd_end_nec_pct;
    s.cs_nec_tolerance_pct = p_.cs_nec_tolerance_pct;
    // Why both always: the two readings differ, and a report that shows only one hides by how much.
    const hevsim::Json trip = j1711::paper_trip_level(t, s);
    // Why no separate CS test yet: the kernel runs one scenario per report (see the docs).
    hevsim::Json cbc = j1711::cycle_by_cycle(t, nullptr, s);
    cbc["cycles_from"] = p_.cycles_from;

    hevsim::Json j = hevsim::Json::object();
    j["method"] = p_.method;
    j["charger_efficiency"] = p_.charger_efficiency;
    j["uf_curve"] = p_.uf_curve;
    j["uf_nd_mi"] = j1711::uf_curve(p_.uf_curve).nd_mi;
    const double eta = j1711::genset_average_efficiency(t);
    j["genset_average_efficiency"] = eta > 0 ? hevsim::Json(eta) : hevsim::Json();
    double m = 0;
    for (std::size_t k = 0; k < t.n; ++k) m += t.speed_mps[k] * t.dt_s;
    j["distance_km"] = m / 1000.0;
    const hevsim::Json& chosen = p_.method == "paper_trip_level" ? trip : cbc;
    for (const std::string& k : j1711::headline_keys()) j[k] = *chosen.find(k);
    j["paper_trip_level"] = trip;
    j["cycle_by_cycle"] = cbc;
    return j;
  }

 private:
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Report, SaeJ1711, "report.sae_j1711",
              "SAE J1711 CD/CS energy consumption (cycle by cycle, and the paper's trip-level reading) with the SAE "
              "J2841 utility factor (eq. 17)")
