// procedure.sae_j1711: the SAE J1711 tests as one procedure (procedure: sae_j1711). The kernel runs
// what next() asks for, in order, each run from rest:
//   a plug-in (Powertrain::charger_kw() > 0): the CD test, the scenario's cycle again and again from
//     the battery's initial SOC, until a cycle's |NEC| <= cd_end_nec_pct % of its fuel energy (of its
//     positive tractive energy when it burns none) or max_cd_cycles cycles ran; then the CS test, the
//     cycle once, from the SOC where the last CD cycle ended (the start of the cycle that met the
//     criterion) or from a stated SOC;
//   a hybrid without a charger: the HEV test, the CS test alone (from the battery's initial SOC or a
//     stated one): J1711 gives it no CD phase.
// NEC = -(chemical energy out) = dSOC/100 C_batt (eq. 8). The figures are report.sae_j1711's, which
// reads the phases of the runs (cd, cs) and the end of CD found here. Sources, and what is not
// verified (the criterion's value: J1711 is paywalled): docs/procedures.md.
#include <hevsim/plugin.hpp>

#include "j1711_sequence.hpp"

namespace {

namespace j1711 = hevsim::j1711;

class SaeJ1711Procedure final : public hevsim::Procedure {
 public:
  struct Params {
    int max_cd_cycles;
    double cd_end_nec_pct;
    std::string cs_start;
    double cs_initial_soc_pct;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.integer("max_cd_cycles", &Params::max_cd_cycles, "",
              "The most cycles of the CD test; the test ends there even if no cycle met the criterion (a warning).")
        .def(30)
        .ge(1)
        .le(200)
        .reason(
            "A bound so that a vehicle that never sustains charge ends; 30 cycles cover 100 % to empty for the "
            "shipped packs (the paper's car: 75 km of CD on 35 km laps). Not in J1711.");
    s.number("cd_end_nec_pct", &Params::cd_end_nec_pct, "%",
             "A CD-test cycle with |NEC| <= this % of its fuel energy (of its positive tractive energy when it burns "
             "no fuel) ends the CD test; it is the first CS cycle, not part of the CD range.")
        .def(1.0)
        .gt(0)
        .le(100)
        .reason(
            "UNVERIFIED: J1711's end-of-test criterion (its section 3.9.1) was not retrieved; 1 % is J1711-2010's CS "
            "tolerance (SAE paper 2026-01-0422's abstract), the same as report.sae_j1711's default.");
    s.choice("cs_start", &Params::cs_start, {"cd_end", "stated"},
             "Where the CS test starts: the SOC at the end of the CD test's last CD cycle, or cs_initial_soc_pct.")
        .def("cd_end")
        .reason("J1711 runs the CS test charge sustaining; the end of the CD test is where the vehicle got there.");
    s.number("cs_initial_soc_pct", &Params::cs_initial_soc_pct, "%",
             "With cs_start: stated, the SOC the CS test (and a hybrid's HEV test) starts at; -1: the battery's own.")
        .def(-1)
        .ge(-1)
        .le(100)
        .reason("Only for a stated start; -1 keeps the battery's initial_soc_pct for a hybrid's test.");
    s.rule([](const Params& p, hevsim::SpecChecker& c) {
      if (p.cs_start == "stated" && p.cs_initial_soc_pct < 0)
        c.error("cs_initial_soc_pct", "cs_start: stated needs a cs_initial_soc_pct of 0-100 %");
    });
    return s;
  }
  SaeJ1711Procedure(const Params& p, hevsim::Context&) : p_(p) {}

  std::size_t max_runs() const override { return static_cast<std::size_t>(p_.max_cd_cycles) + 1; }

  bool next(const hevsim::Plan& plant, const std::vector<hevsim::RunRecord>& done,
            hevsim::ProcedureRun& out) const override {
    j1711::Sequence q;
    q.plug_in = plant.powertrain && plant.powertrain->charger_kw() > 0;
    q.max_cd_cycles = p_.max_cd_cycles;
    q.cd_end_nec_pct = p_.cd_end_nec_pct;
    q.cs_soc_pct = p_.cs_start == "stated" || !q.plug_in ? p_.cs_initial_soc_pct : -1;
    return j1711::next_run(q, j1711::of_sequence(done, ""), out);
  }

  hevsim::Json compute(const std::vector<hevsim::RunRecord>& runs) const override {
    hevsim::Json j = hevsim::Json::object();
    j[j1711::kCdEndKey] = p_.cd_end_nec_pct;
    j["max_cd_cycles"] = p_.max_cd_cycles;
    hevsim::Json cycles = hevsim::Json::array(), warnings = hevsim::Json::array();
    hevsim::Json first = hevsim::Json();
    std::size_t n_cd_test = 0;
    bool plug_in = false;
    for (const auto& r : runs) {
      plug_in = plug_in || r.totals->charger_kw > 0;
      if (r.phase != j1711::kPhaseCd) continue;
      const hevsim::RunTotals& t = *r.totals;
      const double basis = t.fuel_kwh > 0 ? t.fuel_kwh : t.tractive_positive_kwh;
      hevsim::Json c = hevsim::Json::object();
      c["label"] = r.label;
      c["start_soc_pct"] = t.soc_initial_pct;
      c["end_soc_pct"] = t.soc_final_pct;
      c["distance_km"] = t.distance_km;
      c["nec_kwh"] = -t.battery_chemical_out_kwh;
      c["nec_basis"] = t.fuel_kwh > 0 ? "fuel" : basis > 0 ? "tractive" : "none";
      c["nec_pct"] = basis > 0 ? hevsim::Json(-100.0 * t.battery_chemical_out_kwh / basis) : hevsim::Json();
      const bool met = ended(t);
      c["ends_cd_test"] = met;
      if (met && first.kind() == hevsim::Json::Kind::null) first = hevsim::Json(n_cd_test);
      cycles.push_back(c);
      ++n_cd_test;
    }
    j["vehicle"] = plug_in ? "plug_in" : "charge_sustaining";
    j["cd_test_cycles"] = cycles;
    j[j1711::kFirstCsKey] = first;
    j["cd_test_end"] = !plug_in                                   ? "no CD test (no charger)"
                       : first.kind() != hevsim::Json::Kind::null ? "criterion met"
                                                                  : "max_cd_cycles reached";
    if (plug_in && first.kind() == hevsim::Json::Kind::null)
      warnings.push_back("the CD test ended after max_cd_cycles (" + std::to_string(p_.max_cd_cycles) +
                         ") cycles without a cycle meeting the end-of-CD criterion; the CS test started where it "
                         "stopped, and the CD range is a lower bound");
    const hevsim::RunRecord* cs = runs.empty() ? nullptr : &runs.back();
    j["cs_start"] = p_.cs_start;
    j["cs_initial_soc_pct"] =
        cs && cs->phase == j1711::kPhaseCs ? hevsim::Json(cs->totals->soc_initial_pct) : hevsim::Json();
    j["warnings"] = warnings;
    return j;
  }

 private:
  bool ended(const hevsim::RunTotals& t) const { return j1711::ends_cd(t, p_.cd_end_nec_pct); }
  Params p_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Procedure, SaeJ1711Procedure, "procedure.sae_j1711",
              "SAE J1711 test procedure: the CD test (the cycle repeated until the end-of-CD criterion) and the CS "
              "test from where it ended; a hybrid without a charger gets the CS (HEV) test alone")
