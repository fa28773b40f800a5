#pragma once
// One SAE J1711 sequence of runs as procedures ask for them (procedure.sae_j1711, and each cycle of
// procedure.epa_label): a plug-in's CD test (the cycle repeated until a cycle's |NEC| is within the
// end-of-CD criterion, or the declared maximum) and then its CS test from where the last CD cycle
// ended (or a stated SOC); a vehicle without a charger gets the CS test alone. Plugin-internal.
#include <hevsim/roles.hpp>
#include <string>
#include <vector>

#include "j1711_core.hpp"

namespace hevsim::j1711 {

struct Sequence {
  std::string prefix;   ///< of the runs' labels and phases ("" or "city_")
  CycleTrace trace;     ///< the cycle (no samples: the scenario's)
  bool plug_in = true;  ///< a CD test first
  int max_cd_cycles = 30;
  double cd_end_nec_pct = 1;
  double cs_soc_pct = -1;     ///< >= 0: the CS test starts there
  double first_soc_pct = -1;  ///< >= 0: the first run starts there (else where the last run ended)
};

/// Whether a run's |NEC| meets the end-of-CD criterion (charge_sustaining_cycle on its totals).
inline bool ends_cd(const RunTotals& t, double pct) {
  return charge_sustaining_cycle(t.battery_chemical_out_kwh, t.fuel_kwh, t.tractive_positive_kwh, pct);
}

/// The runs of `done` that belong to the sequence (their phase starts with its prefix), in order.
inline std::vector<const RunRecord*> of_sequence(const std::vector<RunRecord>& done, const std::string& prefix) {
  std::vector<const RunRecord*> v;
  for (const auto& r : done)
    if (r.phase.rfind(prefix, 0) == 0 && (r.phase == prefix + kPhaseCd || r.phase == prefix + kPhaseCs))
      v.push_back(&r);
  return v;
}

/// The sequence's next run after `runs` (its runs so far); false when it is complete.
inline bool next_run(const Sequence& q, const std::vector<const RunRecord*>& runs, ProcedureRun& out) {
  for (const RunRecord* r : runs)
    if (r->phase == q.prefix + kPhaseCs) return false;  // the CS test is the last
  out.trace = q.trace;
  auto cs = [&](double soc) {
    out.label = q.prefix + kPhaseCs;
    out.phase = q.prefix + kPhaseCs;
    out.initial_soc_pct = soc;
    return true;
  };
  if (!q.plug_in) return cs(q.cs_soc_pct >= 0 ? q.cs_soc_pct : q.first_soc_pct);
  if (!runs.empty()) {
    const RunTotals& last = *runs.back()->totals;
    const bool met = ends_cd(last, q.cd_end_nec_pct);
    // The last CD cycle ended where the cycle meeting the criterion began (or at the end of the last).
    if (met || runs.size() >= static_cast<std::size_t>(q.max_cd_cycles))
      return cs(q.cs_soc_pct >= 0 ? q.cs_soc_pct : met ? last.soc_initial_pct : last.soc_final_pct);
  }
  out.label = q.prefix + "cd_" + std::to_string(runs.size() + 1);
  out.phase = q.prefix + kPhaseCd;
  out.initial_soc_pct = runs.empty() ? q.first_soc_pct : -1;
  return true;
}

/// The 0-based index of the first CD-test run meeting the criterion (kJudge: none).
inline std::size_t first_cs_index(const std::vector<const RunRecord*>& runs, const std::string& prefix, double pct) {
  std::size_t i = 0;
  for (const RunRecord* r : runs) {
    if (r->phase != prefix + kPhaseCd) continue;
    if (ends_cd(*r->totals, pct)) return i;
    ++i;
  }
  return kJudge;
}

}  // namespace hevsim::j1711
