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

  /// What the report gathers while the run goes: the trip's sums per cycle and per mode.
  class Stream final : public hevsim::ReportStream {
   public:
    Stream(std::size_t col[8], bool genset, bool wheel, j1711::TripAccumulator acc)
        : genset_(genset), wheel_(wheel), acc_(std::move(acc)) {
      for (int i = 0; i < 8; ++i) col_[i] = col[i];
    }
    void row(std::size_t k, const double* v) override {
      j1711::TripAccumulator::Interval x;
      x.mode_cs = v[col_[0]];
      x.speed_mps = v[col_[1]];
      x.battery_kw = v[col_[2]];
      x.battery_loss_kw = v[col_[3]];
      x.fuel_kw = v[col_[4]];
      x.soc_pct = v[col_[5]];
      x.genset_elec_kw = genset_ ? v[col_[6]] : 0.0;
      x.wheel_power_kw = wheel_ ? v[col_[7]] : 0.0;
      if (k == 0) first_soc_ = x.soc_pct;
      acc_.add(x);
    }
    j1711::TripSums finish(double initial_soc_pct) { return acc_.finish(initial_soc_pct); }
    double first_soc() const { return first_soc_; }

   private:
    std::size_t col_[8];
    bool genset_, wheel_;
    j1711::TripAccumulator acc_;
    double first_soc_ = 0;
  };

  std::unique_ptr<hevsim::ReportStream> open(const hevsim::RunStart& run) const override {
    const std::vector<std::string> empty;
    const std::vector<std::string>& names = run.columns ? *run.columns : empty;
    auto find = [&](const char* n) {
      for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == n) return i;
      return names.size();
    };
    const char* need[] = {"mode_cs", "speed_mps", "battery_kw", "battery_loss_kw", "fuel_kw", "soc_pct"};
    std::size_t col[8];
    for (int i = 0; i < 6; ++i) {
      col[i] = find(need[i]);
      if (col[i] == names.size())
        throw hevsim::RuntimeError(std::string("report.sae_j1711: the time series has no column '") + need[i] +
                                   "' (a powertrain run with a battery and a strategy is needed)");
    }
    col[6] = find("genset_elec_kw");
    col[7] = find("wheel_power_kw");
    std::vector<std::pair<std::string, std::size_t>> parts;
    if (run.trace && p_.cycles_from == "trace_parts")
      for (const auto& p : run.trace->parts) parts.emplace_back(p.label, p.first_sample);
    j1711::TripAccumulator acc(j1711::cycles_from_parts(parts, run.intervals), run.dt_s, col[6] < names.size(),
                               settings());
    return std::make_unique<Stream>(col, col[6] < names.size(), col[7] < names.size(), std::move(acc));
  }

  hevsim::Json compute(const hevsim::RunRecord& run) const override {
    // Why a record without a powertrain counts as a plug-in: hand-built trips (tests) name no charger.
    const bool plug_in = !run.totals || !run.totals->powertrain || run.totals->charger_kw > 0;
    if (run.runs) return compute_procedure(run, plug_in);
    j1711::TripSums t = sums_of(run);
    j1711::Settings s = settings();
    s.plug_in = plug_in;
    if (!plug_in) j1711::as_charge_sustaining(t);
    // Why both always: the two readings differ, and a report that shows only one hides by how much.
    const hevsim::Json trip = j1711::paper_trip_level(t, s);
    hevsim::Json cbc = j1711::cycle_by_cycle(t, nullptr, s);
    cbc["cycles_from"] = p_.cycles_from;
    hevsim::Json j = assemble(t, trip, cbc, "run");
    if (!plug_in) j["hev"] = hev(t, s, *run.totals);
    return j;
  }

 private:
  static j1711::TripSums sums_of(const hevsim::RunRecord& run) {
    auto* stream = dynamic_cast<Stream*>(run.stream);
    if (!stream) throw hevsim::RuntimeError("report.sae_j1711: the run has no time series");
    double initial_soc = stream->first_soc();
    if (run.totals && run.totals->battery) initial_soc = run.totals->soc_initial_pct;
    return stream->finish(initial_soc);
  }

  static hevsim::Json hev(const j1711::TripSums& cs, const j1711::Settings& s, const hevsim::RunTotals& tot) {
    return j1711::hev_cs_test(cs, s, tot.fuel_lhv_mj_per_kg, tot.fuel_density_kg_per_l);
  }

  /// A procedure's runs: the CD test's cycles (phases cd and cd_confirm, one cycle per run, the end of
  /// CD where the procedure found it) and the CS test (phase cs) as the separate CS run.
  hevsim::Json compute_procedure(const hevsim::RunRecord& run, bool plug_in) const {
    std::vector<j1711::TripSums> cd, cs;
    std::vector<std::string> cd_labels, cs_labels;
    std::size_t first_confirm = j1711::kJudge;
    // Why the procedure's judgement: it ended the CD test there; the report must not judge anew.
    if (run.procedure)
      if (const hevsim::Json* v = run.procedure->find(j1711::kFirstCsKey))
        if (v->kind() == hevsim::Json::Kind::number) first_confirm = static_cast<std::size_t>(v->number());
    for (const hevsim::RunRecord& r : *run.runs) {
      if (r.phase == j1711::kPhaseCd) {
        cd.push_back(sums_of(r));
        cd_labels.push_back(r.label);
      } else if (r.phase == j1711::kPhaseCs) {
        cs.push_back(sums_of(r));
        cs_labels.push_back(r.label);
      }
    }
    j1711::Settings s = settings();
    s.plug_in = plug_in;
    s.first_cs_cycle = first_confirm == j1711::kJudge ? cd.size() : first_confirm;
    if (cs.empty()) throw hevsim::RuntimeError("report.sae_j1711: the procedure ran no CS test (phase cs)");
    j1711::Settings cs_settings = s;
    cs_settings.first_cs_cycle = j1711::kJudge;
    j1711::TripSums cs_trip = j1711::concatenate(cs, cs_labels, cs_settings);
    if (!plug_in || cd.empty()) {
      // A charge-sustaining hybrid (or a procedure without a CD test): the CS test is the trip.
      s.plug_in = false;
      j1711::as_charge_sustaining(cs_trip);
      const hevsim::Json trip = j1711::paper_trip_level(cs_trip, s);
      hevsim::Json cbc = j1711::cycle_by_cycle(cs_trip, nullptr, s);
      hevsim::Json j = assemble(cs_trip, trip, cbc, "procedure");
      j["hev"] = hev(cs_trip, s, *run.totals);
      return j;
    }
    const j1711::TripSums cd_trip = j1711::concatenate(cd, cd_labels, s);
    const hevsim::Json trip = j1711::paper_trip_level(cd_trip, s);
    hevsim::Json cbc = j1711::cycle_by_cycle(cd_trip, &cs_trip, s);
    hevsim::Json j = assemble(cd_trip, trip, cbc, "procedure");
    if (run.procedure)
      if (const hevsim::Json* v = run.procedure->find(j1711::kCdEndKey)) j["cycle_by_cycle"]["cd_end_nec_pct"] = *v;
    return j;
  }

  hevsim::Json assemble(const j1711::TripSums& t, const hevsim::Json& trip, const hevsim::Json& cbc,
                        const char* source) const {
    hevsim::Json j = hevsim::Json::object();
    if (std::string(source) == "procedure") j["source"] = source;
    j["method"] = p_.method;
    j["charger_efficiency"] = p_.charger_efficiency;
    j["uf_curve"] = p_.uf_curve;
    j["uf_nd_mi"] = j1711::uf_curve(p_.uf_curve).nd_mi;
    const double eta = j1711::genset_average_efficiency(t);
    j["genset_average_efficiency"] = eta > 0 ? hevsim::Json(eta) : hevsim::Json();
    j["distance_km"] = t.all.km();
    const hevsim::Json& chosen = p_.method == "paper_trip_level" ? trip : cbc;
    for (const std::string& k : j1711::headline_keys()) j[k] = *chosen.find(k);
    j["paper_trip_level"] = trip;
    j["cycle_by_cycle"] = cbc;
    return j;
  }

  j1711::Settings settings() const {
    j1711::Settings s;
    s.charger_efficiency = p_.charger_efficiency;
    s.uf_curve = p_.uf_curve;
    s.soc_correction_efficiency = p_.soc_correction_efficiency;
    s.cd_end_nec_pct = p_.cd_end_nec_pct;
    s.cs_nec_tolerance_pct = p_.cs_nec_tolerance_pct;
    return s;
  }
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Report, SaeJ1711, "report.sae_j1711",
              "SAE J1711 CD/CS energy consumption (cycle by cycle, and the paper's trip-level reading) with the SAE "
              "J2841 utility factor (eq. 17)")
