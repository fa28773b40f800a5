// Drive-cycle plugins: cycle.csv (a speed trace file), cycle.standard (the EPA traces shipped in
// data/cycles, see data/cycles/PROVENANCE.md) and cycle.composite (segments, laps, pauses).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <hevsim/limits.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>

namespace {

using hevsim::ConfigError;
using hevsim::CycleTrace;
using hevsim::Mark;

/// The sources of `seg`'s samples from `first` on, appended at the end of `out` (the keys of a
/// nested section prefixed with `key`, its place in the composite: "segments[1]").
void add_sources(CycleTrace& out, const CycleTrace& seg, std::size_t first, const std::string& key) {
  const std::size_t at = out.time_s.size();
  for (std::size_t i = 0; i < seg.sources.size(); ++i) {
    CycleTrace::Source s = seg.sources[i];
    const std::size_t end = i + 1 < seg.sources.size() ? seg.sources[i + 1].first_sample : seg.size();
    if (end <= first) continue;
    const std::size_t skip = s.first_sample < first ? first - s.first_sample : 0;
    if (skip)
      s.lines.erase(s.lines.begin(), s.lines.begin() + static_cast<std::ptrdiff_t>(std::min(skip, s.lines.size())));
    s.first_sample = at + (s.first_sample + skip - first);
    if (!key.empty()) s.key = key + "." + s.key;
    out.sources.push_back(std::move(s));
  }
}

/// Repeats the last sample of every channel (a sample added at a pause).
void hold_channels(CycleTrace& out) {
  for (auto& c : out.channels) c.values.push_back(c.values.back());
}

/// Appends `seg` to `out`. Where the joining speeds are equal the two samples merge into one;
/// otherwise `seg` starts one of its own sample intervals later (a linear ramp joins them).
/// `pause_s` of standstill is inserted first when > 0. A channel is kept only when every segment
/// carries it (in a composite of traces with and without gears, there are none).
void append(CycleTrace& out, const CycleTrace& seg, double pause_s, const std::string& label,
            const std::string& key = "") {
  if (seg.size() == 0) return;
  const bool was_empty = out.time_s.empty();
  double offset = 0;
  std::size_t first = 0;
  if (!out.time_s.empty()) {
    const double t_end = out.time_s.back();
    if (pause_s > 0) {
      out.sources.push_back({out.time_s.size(), "", "pause_s", {}});
      if (out.speed_mps.back() != 0.0) {
        out.time_s.push_back(t_end + 1.0);
        out.speed_mps.push_back(0.0);
        out.grade_rad.push_back(out.grade_rad.back());
        hold_channels(out);
      }
      out.time_s.push_back(out.time_s.back() + pause_s);
      out.speed_mps.push_back(0.0);
      out.grade_rad.push_back(out.grade_rad.back());
      hold_channels(out);
    }
    const double te = out.time_s.back();
    if (seg.speed_mps.front() == out.speed_mps.back()) {
      offset = te - seg.time_s.front();
      first = 1;
    } else {
      const double step = seg.size() > 1 ? seg.time_s[1] - seg.time_s[0] : 1.0;
      offset = te + step - seg.time_s.front();
    }
  } else {
    offset = -seg.time_s.front();
    for (const auto& c : seg.channels) out.channels.push_back({c.name, {}});
  }
  // Which of seg's channels feeds each kept channel of out.
  std::vector<const hevsim::Channel*> from;
  for (std::size_t c = 0; c < out.channels.size();) {
    const hevsim::Channel* sc = seg.channel(out.channels[c].name);
    if (!sc) {
      out.channels.erase(out.channels.begin() + static_cast<std::ptrdiff_t>(c));
      continue;
    }
    from.push_back(sc);
    ++c;
  }
  (void)was_empty;
  out.parts.push_back({label, out.time_s.empty() ? 0 : out.time_s.size() - (first ? 1 : 0)});
  add_sources(out, seg, first, key);
  for (std::size_t k = first; k < seg.size(); ++k) {
    out.time_s.push_back(seg.time_s[k] + offset);
    out.speed_mps.push_back(seg.speed_mps[k]);
    out.grade_rad.push_back(seg.grade_rad.empty() ? 0.0 : seg.grade_rad[k]);
    for (std::size_t c = 0; c < from.size(); ++c) out.channels[c].values.push_back(from[c]->values[k]);
  }
}

/// Reads a speed trace; every problem is reported at its line in the CSV file.
CycleTrace read_trace(const std::string& file, const Mark& named_at, const std::string& key,
                      const std::string& time_col, const std::string& speed_col, const std::string& unit,
                      const std::string& grade_col, const std::string& grade_unit, const std::string& gear_col = "",
                      const std::vector<std::string>& channel_cols = {}) {
  const hevsim::CsvTable t = hevsim::read_csv_table(file, named_at, key);
  auto need = [&](const std::string& c) {
    const int i = t.index(c);
    if (i < 0) {
      throw ConfigError(Mark{file, 1, 1}, key, t.no_column(c));
    }
    return static_cast<std::size_t>(i);
  };
  const std::size_t ti = need(time_col), vi = need(speed_col);
  const double scale = unit == "kmh" ? 1.0 / 3.6 : unit == "mph" ? 0.44704 : 1.0;
  CycleTrace tr;
  tr.name = std::filesystem::path(file).stem().string();
  tr.time_s = t.columns[ti];
  tr.sources.push_back({0, file, key.substr(key.find('.') + 1), t.lines});
  tr.speed_mps.reserve(t.rows());
  hevsim::Diagnostics d;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const double v = t.columns[vi][r];
    if (v < 0) d.error(Mark{file, t.lines[r], 1}, key, "negative speed (got " + std::to_string(v) + ")");
    tr.speed_mps.push_back(v * scale);
    if (r > 0 && !(tr.time_s[r] > tr.time_s[r - 1]))
      d.error(Mark{file, t.lines[r], 1}, key,
              std::string(tr.time_s[r] == tr.time_s[r - 1] ? "duplicated" : "non-monotonic") +
                  " time: " + std::to_string(tr.time_s[r]) + " s after " + std::to_string(tr.time_s[r - 1]) + " s");
    if (d.size() >= 20) break;
  }
  if (t.rows() < 2) d.error(Mark{file, t.lines.empty() ? 1 : t.lines[0], 1}, key, "a cycle needs at least two samples");
  if (!grade_col.empty()) {
    const std::size_t gi = need(grade_col);
    for (double g : t.columns[gi]) {
      const double rad = grade_unit == "pct" ? std::atan(g / 100.0) : grade_unit == "deg" ? g * M_PI / 180.0 : g;
      tr.grade_rad.push_back(rad);
    }
  } else {
    tr.grade_rad.assign(tr.time_s.size(), 0.0);
  }
  if (!gear_col.empty()) {
    const std::size_t gi = need(gear_col);
    for (std::size_t r = 0; r < t.rows(); ++r) {
      const double g = t.columns[gi][r];
      if (!(g >= 1 && g <= 20 && g == std::floor(g))) {
        d.error(Mark{file, t.lines[r], 1}, key,
                "gear must be a whole number 1 .. 20 (got " + hevsim::format_number(g) + ")");
        if (d.size() >= 20) break;
      }
    }
    tr.channels.push_back({"gear", t.columns[gi]});
  }
  for (const auto& c : channel_cols) {
    if (c == "gear" && !gear_col.empty())
      throw ConfigError(named_at, "cycle.channels", "'gear' is already the channel of gear_column '" + gear_col + "'");
    if (tr.channel(c)) throw ConfigError(named_at, "cycle.channels", "column '" + c + "' is named twice");
    tr.channels.push_back({c, t.columns[need(c)]});
  }
  d.throw_if_any();
  return tr;
}

class CsvCycle final : public hevsim::Cycle {
 public:
  struct Params {
    std::string file, time_column, speed_column, speed_unit, grade_column, grade_unit, gear_column;
    std::vector<std::string> channels;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path("file", &Params::file, "CSV speed trace (relative to the scenario file).");
    s.string("time_column", &Params::time_column, "Name of the time column [s].").def("time_s");
    s.string("speed_column", &Params::speed_column, "Name of the speed column.").def("speed_mps");
    s.choice("speed_unit", &Params::speed_unit, {"mps", "kmh", "mph"}, "Unit of the speed column.").def("mps");
    s.string("grade_column", &Params::grade_column, "Optional road-grade column (\"\" for flat road).").def("");
    s.choice("grade_unit", &Params::grade_unit, {"pct", "deg", "rad"},
             "Unit of the grade column (pct = 100 tan(alpha)).")
        .def("pct");
    s.string("gear_column", &Params::gear_column, "Optional column of prescribed gears 1, 2, ... (\"\" for none).")
        .def("")
        .reason(
            "Most traces leave the gear to the vehicle; some (the Japanese 10-15 mode of the DP literature) prescribe "
            "it.");
    s.strings("channels", &Params::channels,
              "Further columns carried with the trace as named channels (held between samples), for powertrains, "
              "strategies and reports that read them (the time series of a run does not show them).")
        .def_empty();
    return s;
  }
  CsvCycle(const Params& p, hevsim::Context&) {
    trace_ = read_trace(p.file, Mark{p.file, 0, 0}, "cycle.file", p.time_column, p.speed_column, p.speed_unit,
                        p.grade_column, p.grade_unit, p.gear_column, p.channels);
  }
  CycleTrace trace() const override { return trace_; }

 private:
  CycleTrace trace_;
};

const std::vector<std::string>& standard_names() {
  static const std::vector<std::string> n = {"udds", "ftp75", "hwfet", "us06", "us06_city", "us06_highway",
                                             "505",  "eec",   "la92",  "nycc", "sc03"};
  return n;
}

CycleTrace standard_trace(const std::string& name, const std::string& data_dir) {
  const std::string dir = data_dir + "/cycles/";
  auto load = [&](const std::string& stem) {
    const std::string f = dir + stem + ".csv";
    CycleTrace t = read_trace(f, Mark{f, 0, 0}, "cycle.name", "time_s", "speed_mps", "mps", "", "pct");
    t.name = stem == "udds505" ? "505" : stem;
    return t;
  };
  if (name == "eec") {
    // Why: the E&EC trace is not published; this composite of its four named parts is an
    // approximation (35.17 km, where the paper states 22.55 km). See docs/cycles.md.
    CycleTrace out;
    out.name = "eec";
    for (const char* s : {"udds505", "hwfet", "us06_city", "us06_highway"}) {
      CycleTrace seg = load(s);
      append(out, seg, 0.0, seg.name);
    }
    return out;
  }
  CycleTrace t = load(name == "505" ? "udds505" : name);
  t.parts.push_back({t.name, 0});
  return t;
}

class StandardCycle final : public hevsim::Cycle {
 public:
  struct Params {
    std::string name;
    double speed_scale = 1;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.choice("name", &Params::name, standard_names(),
             "EPA trace shipped with hevsim; eec = 505 + HWFET + US06 City + US06 Highway (an approximation of the "
             "unpublished E&EC trace: 35.17 km, not 22.55 km); la92, nycc, sc03 are kept for held-out evaluation.");
    s.number("speed_scale", &Params::speed_scale, "",
             "Every speed of the trace times this factor, on the same time base (accelerations scale with it): a "
             "more or less aggressive variant of the cycle, e.g. to cover a vehicle's speed and power range in "
             "training (docs/sdp.md). The trace's name gains the factor.")
        .def(1.0)
        .gt(0)
        .le(3)
        .reason("1 drives the standard trace as published.");
    return s;
  }
  StandardCycle(const Params& p, hevsim::Context& ctx) : trace_(standard_trace(p.name, ctx.data_dir())) {
    if (p.speed_scale == 1) return;
    for (double& v : trace_.speed_mps) v *= p.speed_scale;
    trace_.name += " x" + hevsim::format_number(p.speed_scale);
  }
  CycleTrace trace() const override { return trace_; }

 private:
  CycleTrace trace_;
};

class CompositeCycle final : public hevsim::Cycle {
 public:
  struct Params {
    std::vector<hevsim::Value> segments;
    int laps = 1;
    double pause_s = 0;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.sections("segments", &Params::segments, "cycle", "Cycle sections driven one after another.").min_items(1);
    s.integer("laps", &Params::laps, "", "How many times the segment list is repeated.").def(1).ge(1).le(1000);
    s.number("pause_s", &Params::pause_s, "s", "Standstill inserted between segments and laps.").def(0.0).ge(0);
    return s;
  }
  CompositeCycle(const Params& p, hevsim::Context& ctx) {
    std::vector<CycleTrace> segs;
    for (const auto& sec : p.segments) segs.push_back(ctx.create<hevsim::Cycle>(sec)->trace());
    // Sizes checked before anything is appended: nested composites multiply their laps.
    double per_lap = 0;
    for (const auto& seg : segs) per_lap += static_cast<double>(seg.size()) + 2;  // + pause samples
    const double total = per_lap * p.laps;
    if (total > static_cast<double>(hevsim::limits::kTraceSamples))
      throw ConfigError(Mark{}, "laps",
                        std::to_string(p.laps) + " laps of " +
                            std::to_string(static_cast<unsigned long long>(per_lap)) + " samples make a trace of " +
                            hevsim::format_number(total) + " samples, more than the limit of " +
                            std::to_string(hevsim::limits::kTraceSamples));
    trace_.name = "composite";
    for (int lap = 0; lap < p.laps; ++lap)
      for (std::size_t i = 0; i < segs.size(); ++i)
        append(trace_, segs[i], trace_.time_s.empty() ? 0.0 : p.pause_s,
               (p.laps > 1 ? "lap" + std::to_string(lap + 1) + "/" : std::string()) + segs[i].name,
               "segments[" + std::to_string(i) + "]");
    if (segs.size() == 1) trace_.name = segs.front().name + (p.laps > 1 ? "x" + std::to_string(p.laps) : "");
  }
  CycleTrace trace() const override { return trace_; }

 private:
  CycleTrace trace_;
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Cycle, CsvCycle, "cycle.csv",
              "Speed trace from a CSV file (time, speed, optional grade and gear)")
HEVSIM_PLUGIN(hevsim::Cycle, StandardCycle, "cycle.standard",
              "EPA drive cycles shipped with hevsim (UDDS, FTP-75, HWFET, US06, ...)")
HEVSIM_PLUGIN(hevsim::Cycle, CompositeCycle, "cycle.composite",
              "Cycle segments in sequence, repeated for laps, with optional pauses")
