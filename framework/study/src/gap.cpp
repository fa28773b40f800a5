// Gap attribution between two run folders of the same trip (study/gap.hpp, docs/tuning.md).
#include "study/gap.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <hevsim/diagnostics.hpp>
#include <hevsim/table.hpp>
#include <hevsim/text.hpp>
#include <map>
#include <set>

#include "matrix/matrix.hpp"

namespace fs = std::filesystem;

namespace hevsim::study {
namespace {

/// A run folder as read: its summary and its time series.
struct RunFolderData {
  std::string dir;
  Json summary;
  CsvTable ts;
};

const Json& need(const Json& j, const std::string& path, const std::string& file) {
  const Json* v = j.find_path(path);
  if (!v) throw InputError(file + ": no '" + path + "' (not a hevsim run summary?)");
  return *v;
}

RunFolderData read_run(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("'" + excerpt(dir, 200) + "' is not a run folder (no such folder)");
  RunFolderData r;
  r.dir = dir;
  const std::string sfile = (fs::path(dir) / "summary.json").string();
  r.summary = matrix::read_json_file(sfile, "summary files");
  const Json& ts = need(r.summary, "output.timeseries", sfile);
  if (ts.kind() != Json::Kind::string || ts.string() != "full")
    throw InputError(sfile + ": the run wrote its time series '" +
                     (ts.kind() == Json::Kind::string ? excerpt(ts.string(), 40) : std::string("?")) +
                     "'; gap needs every interval (run it with output: {timeseries: full})");
  const std::string tfile = (fs::path(dir) / "timeseries.csv").string();
  r.ts = read_csv_table(tfile, Mark{tfile, 0, 0}, "timeseries.csv");
  const double n = need(r.summary, "scenario.intervals", sfile).number();
  if (static_cast<double>(r.ts.rows()) != n)
    throw InputError(tfile + ": " + std::to_string(r.ts.rows()) + " rows, but the summary counts " + format_number(n) +
                     " intervals");
  return r;
}

const std::vector<double>& column(const RunFolderData& r, const std::string& name) {
  const int i = r.ts.index(name);
  if (i < 0) throw InputError(r.ts.file + ": " + r.ts.no_column(name) + "; gap reads a powertrain run's time series");
  return r.ts.columns[static_cast<std::size_t>(i)];
}

/// The two runs drive the same trip: same cycle, vehicle and time step, and the same requested
/// wheel power at every interval.
void check_same_trip(const RunFolderData& a, const RunFolderData& b) {
  for (const char* k : {"scenario.cycle_type", "scenario.vehicle_type", "scenario.time_step_s", "scenario.intervals",
                        "cycle.distance_km", "cycle.duration_s"}) {
    const Json* x = a.summary.find_path(k);
    const Json* y = b.summary.find_path(k);
    if (!x || !y || x->dump(0) != y->dump(0))
      throw InputError("not the same trip: " + std::string(k) + " is " + (x ? excerpt(x->dump(0), 60) : "absent") +
                       " in " + a.dir + " and " + (y ? excerpt(y->dump(0), 60) : "absent") + " in " + b.dir);
  }
  const Json* va = a.summary.find("vehicle");
  const Json* vb = b.summary.find("vehicle");
  if ((va ? va->dump(0) : "") != (vb ? vb->dump(0) : ""))
    throw InputError("not the same trip: the vehicles differ (summary.json 'vehicle' of " + a.dir + " and " + b.dir +
                     ")");
  for (const char* c : {"time_s", "wheel_power_kw"}) {
    const auto& x = column(a, c);
    const auto& y = column(b, c);
    for (std::size_t k = 0; k < x.size(); ++k)
      if (std::fabs(x[k] - y[k]) > 1e-9 * std::max(1.0, std::fabs(x[k])))
        throw InputError("not the same trip: " + std::string(c) + " differs at interval " + std::to_string(k) + " (" +
                         format_number(x[k]) + " in " + a.dir + ", " + format_number(y[k]) + " in " + b.dir + ")");
  }
}

/// The operating-point table: one row per distinct engine output when there are at most a dozen
/// (fixed gen-set points), else bins of `bin_kw`; then the fired and off rows.
std::vector<OperatingPoint> operating_points(const std::vector<double>& out_kw, const std::vector<double>& fuel_kw,
                                             const std::vector<int>& state, double h, double bin_kw) {
  std::set<double> distinct;
  for (std::size_t k = 0; k < state.size(); ++k)
    if (state[k] == 2) distinct.insert(std::round(out_kw[k] * 2.0) / 2.0);
  const bool points = distinct.size() <= 12;
  std::map<double, OperatingPoint> rows;
  OperatingPoint fired{"fired (start, warm-up)"}, off{"off"};
  for (std::size_t k = 0; k < state.size(); ++k) {
    OperatingPoint* row = state[k] == 2 ? nullptr : state[k] == 1 ? &fired : &off;
    if (!row) {
      const double key = points ? std::round(out_kw[k] * 2.0) / 2.0 : std::floor(out_kw[k] / bin_kw) * bin_kw;
      row = &rows[key];
      row->label =
          points ? format_number(key, 4) + " kW" : format_number(key, 4) + "-" + format_number(key + bin_kw, 4) + " kW";
    }
    row->time_s += h * 3600.0;
    row->output_kwh += out_kw[k] * h;
    row->fuel_kwh += fuel_kw[k] * h;
  }
  std::vector<OperatingPoint> out;
  for (auto& kv : rows) {
    kv.second.output_kw = kv.second.time_s > 0 ? kv.second.output_kwh / (kv.second.time_s / 3600.0) : 0.0;
    out.push_back(kv.second);
  }
  if (fired.time_s > 0) out.push_back(fired);
  out.push_back(off);
  return out;
}

/// The sums of one run's time series.
RunTotalsFromSeries totals(const RunFolderData& r, const GapOptions& o) {
  RunTotalsFromSeries t;
  t.dir = r.dir;
  const Json* nm = r.summary.find_path("scenario.name");
  t.name = nm && nm->kind() == Json::Kind::string ? nm->string() : fs::path(r.dir).filename().string();
  const Json* st = r.summary.find_path("strategy.type");
  t.strategy = st && st->kind() == Json::Kind::string ? st->string() : "";
  const double h = r.summary.find_path("scenario.time_step_s")->number() / 3600.0;
  const auto& fuel = column(r, "fuel_kw");
  const auto& es = column(r, "engine_state");
  const int le_i = r.ts.index("engine_loss_kw");
  const std::size_t n = fuel.size();
  std::vector<double> out(n, 0.0);
  std::vector<int> state(n, 0);
  int prev = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double le = le_i >= 0 ? r.ts.columns[static_cast<std::size_t>(le_i)][k] : fuel[k];
    out[k] = fuel[k] - le;
    state[k] = es[k] >= 1.5 ? 2 : (es[k] >= 0.5 || fuel[k] > 0) ? 1 : 0;
    t.fuel_kwh += fuel[k] * h;
    t.output_kwh += out[k] * h;
    if (state[k] == 2) {
      t.delivering_fuel_kwh += fuel[k] * h;
      t.delivering_output_kwh += out[k] * h;
    } else {
      t.fired_fuel_kwh += fuel[k] * h;
      t.fired_output_kwh += out[k] * h;
    }
    if (prev == 0 && state[k] != 0) ++t.starts;
    prev = state[k];
  }
  auto sum = [&](const char* c) {
    double s = 0;
    for (double v : column(r, c)) s += v * h;
    return s;
  };
  t.wheel_kwh = sum("wheel_delivered_kw");
  t.trace_miss_kwh = sum("trace_miss_kw");
  t.friction_kwh = sum("friction_brake_kw");
  t.accessory_kwh = sum("accessory_kw");
  t.obd_kwh = sum("obd_kw");
  double all_losses = 0;
  for (std::size_t c = 0; c < r.ts.header.size(); ++c) {
    const std::string& name = r.ts.header[c];
    const std::string suffix = "_loss_kw";
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    if (name == "engine_loss_kw" || name == "battery_loss_kw") continue;
    double s = 0;
    for (double v : r.ts.columns[c]) s += v * h;
    t.losses.emplace_back(name.substr(0, name.size() - suffix.size()), s);
    all_losses += s;
  }
  t.battery = r.ts.index("battery_kw") >= 0;
  double chem = 0;
  if (t.battery) {
    const double lb = sum("battery_loss_kw");
    t.losses.emplace_back("battery", lb);
    all_losses += lb;
    chem = sum("battery_kw") + lb;
    t.stored_kwh = -chem;
    const auto& soc = column(r, "soc_pct");
    const Json* s0 = r.summary.find_path("soc.initial_pct");
    t.soc_initial_pct = s0 ? s0->number() : soc.front();
    t.soc_final_pct = soc.back();
  }
  const double le_total = t.fuel_kwh - t.output_kwh;
  t.ledger_residual_kwh = (t.fuel_kwh + chem) - (t.wheel_kwh + all_losses + le_total + t.accessory_kwh + t.obd_kwh);
  t.points = operating_points(out, fuel, state, h, o.bin_kw);
  std::set<std::pair<double, double>> curve;
  for (std::size_t k = 0; k < n; ++k)
    if (state[k] == 2 && fuel[k] > 0)
      curve.insert({std::round(out[k] * 10.0) / 10.0, std::round(1000.0 * out[k] / fuel[k]) / 1000.0});
  t.curve.assign(curve.begin(), curve.end());
  return t;
}

double loss_of(const RunTotalsFromSeries& t, const std::string& name) {
  for (const auto& l : t.losses)
    if (l.first == name) return l.second;
  return 0.0;
}

}  // namespace

GapResult gap(const std::string& base_dir, const std::string& other_dir, const GapOptions& o) {
  const RunFolderData a = read_run(base_dir), b = read_run(other_dir);
  check_same_trip(a, b);
  GapResult g;
  g.base = totals(a, o);
  g.other = totals(b, o);
  const double eta_a = g.base.converter_efficiency(), eta_b = g.other.converter_efficiency();
  const double eta_ref = eta_a > 0 ? eta_a : eta_b;
  if (!(eta_ref > 0)) throw InputError("neither run delivers engine power: there is no fuel to attribute");
  const double p = 1.0 / eta_ref;
  g.correction_efficiency = o.correction_efficiency > 0 ? o.correction_efficiency : eta_ref;
  g.correction_source = o.correction_efficiency > 0 ? "given"
                        : eta_a > 0 ? "the base run's average fuel-converter efficiency (engine output / fuel while "
                                      "delivering)"
                                    : "the other run's average fuel-converter efficiency (the base delivers nothing)";
  const double dS = g.other.stored_kwh - g.base.stored_kwh;
  g.raw_difference_kwh = g.other.fuel_kwh - g.base.fuel_kwh;
  g.stored_energy_kwh = dS / g.correction_efficiency;
  g.soc_corrected_difference_kwh = g.raw_difference_kwh - g.stored_energy_kwh;
  auto add = [&](std::string key, std::string label, double v) { g.terms.push_back({key, label, v}); };
  add("converter_efficiency", "fuel-converter efficiency",
      eta_b > 0 ? g.other.delivering_output_kwh * (1.0 / eta_b - p) : 0.0);
  add("starts_warmup", "starts and warm-up",
      (g.other.fired_fuel_kwh - g.base.fired_fuel_kwh) - p * (g.other.fired_output_kwh - g.base.fired_output_kwh));
  add("obd", "OBD", p * (g.other.obd_kwh - g.base.obd_kwh));
  std::vector<std::string> names;
  for (const auto& l : g.base.losses) names.push_back(l.first);
  for (const auto& l : g.other.losses)
    if (std::find(names.begin(), names.end(), l.first) == names.end()) names.push_back(l.first);
  for (const auto& nm : names) add("loss_" + nm, nm + " losses", p * (loss_of(g.other, nm) - loss_of(g.base, nm)));
  add("accessories", "accessories", p * (g.other.accessory_kwh - g.base.accessory_kwh));
  add("trace_miss", "trace miss (wheel energy not delivered)", -p * (g.other.trace_miss_kwh - g.base.trace_miss_kwh));
  add("friction_braking", "friction braking (braking energy not recovered)",
      p * (g.other.friction_kwh - g.base.friction_kwh));
  if (o.correction_efficiency > 0)
    add("stored_energy_valuation", "stored energy at the converter's efficiency, not the correction's",
        dS * (p - 1.0 / g.correction_efficiency));
  double sum = 0;
  for (const auto& t : g.terms) sum += t.fuel_kwh;
  g.residual_kwh = g.soc_corrected_difference_kwh - sum;
  for (const auto* t : {&g.base, &g.other})
    if (std::fabs(t->ledger_residual_kwh) > 1e-6 * std::max(1.0, t->fuel_kwh))
      g.warnings.push_back(t->dir + ": its energy ledger does not close (" + format_number(t->ledger_residual_kwh) +
                           " kWh); the residual term carries it");
  if (std::fabs(g.other.soc_initial_pct - g.base.soc_initial_pct) > 1e-9 && g.base.battery && g.other.battery)
    g.warnings.push_back("the runs start at different SOC (" + format_number(g.base.soc_initial_pct, 6) + " and " +
                         format_number(g.other.soc_initial_pct, 6) + " %); the stored-energy term is their change");
  return g;
}

namespace {

Json run_json(const RunTotalsFromSeries& t) {
  Json j = Json::object();
  j["dir"] = t.dir;
  j["name"] = t.name;
  j["strategy"] = t.strategy;
  j["fuel_kwh"] = t.fuel_kwh;
  j["fired_fuel_kwh"] = t.fired_fuel_kwh;
  j["engine_output_kwh"] = t.output_kwh;
  j["delivering_fuel_kwh"] = t.delivering_fuel_kwh;
  j["delivering_output_kwh"] = t.delivering_output_kwh;
  j["converter_efficiency"] = t.converter_efficiency();
  j["engine_starts"] = static_cast<unsigned long>(t.starts);
  j["wheel_net_kwh"] = t.wheel_kwh;
  j["trace_miss_kwh"] = t.trace_miss_kwh;
  j["friction_brake_kwh"] = t.friction_kwh;
  j["accessory_kwh"] = t.accessory_kwh;
  j["obd_kwh"] = t.obd_kwh;
  j["stored_kwh"] = t.stored_kwh;
  if (t.battery) {
    j["soc_initial_pct"] = t.soc_initial_pct;
    j["soc_final_pct"] = t.soc_final_pct;
  }
  Json losses = Json::object();
  for (const auto& l : t.losses) losses[l.first + "_kwh"] = l.second;
  j["losses"] = losses;
  j["ledger_residual_kwh"] = t.ledger_residual_kwh;
  Json pts = Json::array();
  for (const auto& p : t.points) {
    Json pj = Json::object();
    pj["label"] = p.label;
    pj["output_kw"] = p.output_kw;
    pj["time_s"] = p.time_s;
    pj["output_kwh"] = p.output_kwh;
    pj["fuel_kwh"] = p.fuel_kwh;
    pj["efficiency"] = p.efficiency();
    pts.push_back(pj);
  }
  j["operating_points"] = pts;
  Json cx = Json::array(), cy = Json::array();
  for (const auto& c : t.curve) {
    cx.push_back(c.first);
    cy.push_back(c.second);
  }
  Json curve = Json::object();
  curve["output_kw"] = cx;
  curve["efficiency"] = cy;
  j["curve"] = curve;
  return j;
}

std::string row(const std::string& label, double v, double total) {
  char b[200];
  const double share = total != 0 && v != 0 ? 100.0 * v / total : 0.0;
  // Why %.3g for tiny values: the residual is round-off and must not print as "-0.0000".
  if (v != 0 && std::fabs(v) < 5e-5)
    std::snprintf(b, sizeof b, "  %-56s %12.3g  %7.1f %%\n", label.c_str(), v, share);
  else
    std::snprintf(b, sizeof b, "  %-56s %+12.4f  %7.1f %%\n", label.c_str(), v == 0 ? 0.0 : v, share);
  return b;
}

std::string points_text(const RunTotalsFromSeries& t) {
  std::string s = "operating points of " + t.name + " (" + t.dir + "):\n";
  char b[200];
  std::snprintf(b, sizeof b, "  %-28s %10s %12s %12s %11s\n", "engine output", "time s", "output kWh", "fuel kWh",
                "efficiency");
  s += b;
  for (const auto& p : t.points) {
    std::snprintf(b, sizeof b, "  %-28s %10.0f %12.4f %12.4f %11.4f\n", p.label.c_str(), p.time_s, p.output_kwh,
                  p.fuel_kwh, p.efficiency());
    s += b;
  }
  return s;
}

}  // namespace

Json gap_json(const GapResult& g) {
  Json j = Json::object();
  j["hevsim_gap"] = 1;
  j["base"] = run_json(g.base);
  j["other"] = run_json(g.other);
  Json c = Json::object();
  c["value"] = g.correction_efficiency;
  c["source"] = g.correction_source;
  j["correction_efficiency"] = c;
  j["raw_difference_kwh"] = g.raw_difference_kwh;
  j["stored_energy_kwh"] = g.stored_energy_kwh;
  j["soc_corrected_difference_kwh"] = g.soc_corrected_difference_kwh;
  Json terms = Json::array();
  for (const auto& t : g.terms) {
    Json tj = Json::object();
    tj["key"] = t.key;
    tj["label"] = t.label;
    tj["fuel_kwh"] = t.fuel_kwh;
    terms.push_back(tj);
  }
  j["terms"] = terms;
  j["residual_kwh"] = g.residual_kwh;
  Json w = Json::array();
  for (const auto& x : g.warnings) w.push_back(x);
  j["warnings"] = w;
  return j;
}

std::string gap_text(const GapResult& g) {
  std::string s = "gap: " + g.other.name + " (" + g.other.strategy + ") - " + g.base.name + " (" + g.base.strategy +
                  "), fuel in kWh (share of the SOC-corrected difference)\n";
  s += "correction efficiency " + format_number(g.correction_efficiency, 4) + ": " + g.correction_source + "\n";
  s += row("raw fuel difference", g.raw_difference_kwh, g.soc_corrected_difference_kwh);
  std::string stored = "energy stored at the end";
  if (g.base.battery && g.other.battery)
    stored += " (final SOC " + format_number(g.other.soc_final_pct, 5) + " vs " +
              format_number(g.base.soc_final_pct, 5) + " %)";
  s += row(stored, g.stored_energy_kwh, g.soc_corrected_difference_kwh);
  s += row("SOC-corrected fuel difference", g.soc_corrected_difference_kwh, g.soc_corrected_difference_kwh);
  for (const auto& t : g.terms) s += row("  " + t.label, t.fuel_kwh, g.soc_corrected_difference_kwh);
  s += row("  residual (round-off, ledger residuals)", g.residual_kwh, g.soc_corrected_difference_kwh);
  s += points_text(g.base) + points_text(g.other);
  for (const auto& w : g.warnings) s += "warning: " + w + "\n";
  return s;
}

}  // namespace hevsim::study
