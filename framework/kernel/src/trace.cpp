// Resampling a cycle trace to the scenario time step, and the drive-cycle analysis of Table 2.
#include <algorithm>
#include <cmath>
#include <limits>

#include "kernel/limits.hpp"
#include "kernel/run_checks.hpp"
#include "kernel/runner.hpp"

namespace hevsim::kernel {

CycleTrace resample(const CycleTrace& in, double dt) {
  CycleTrace out;
  out.name = in.name;
  if (in.size() < 2) throw RuntimeError("cycle '" + in.name + "' has fewer than two samples");
  const double t0 = in.time_s.front(), t1 = in.time_s.back();
  const std::size_t n = checked_interval_count(t1 - t0, dt) + 1;  // limits::kRunIntervals
  out.time_s.resize(n);
  out.speed_mps.resize(n);
  out.grade_rad.resize(n);
  for (const Channel& c : in.channels) {
    if (c.values.size() != in.size())
      throw RuntimeError("cycle '" + in.name + "': channel '" + c.name + "' has " + std::to_string(c.values.size()) +
                         " values for " + std::to_string(in.size()) + " samples");
    out.channels.push_back({c.name, std::vector<double>(n)});
  }
  std::size_t j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = t0 + static_cast<double>(k) * dt;
    while (j + 2 < in.size() && in.time_s[j + 1] <= t) ++j;
    const double a = in.time_s[j], b = in.time_s[j + 1];
    const double w = std::clamp((t - a) / (b - a), 0.0, 1.0);
    out.time_s[k] = t - t0;
    out.speed_mps[k] = in.speed_mps[j] + w * (in.speed_mps[j + 1] - in.speed_mps[j]);
    const double ga = in.grade_rad.empty() ? 0.0 : in.grade_rad[j];
    const double gb = in.grade_rad.empty() ? 0.0 : in.grade_rad[j + 1];
    out.grade_rad[k] = ga + w * (gb - ga);
    // Why the sample at or before t: a channel's value (a prescribed gear) holds until the next
    // sample gives another.
    const std::size_t held = w >= 1.0 - 1e-9 ? j + 1 : j;
    for (std::size_t c = 0; c < in.channels.size(); ++c) out.channels[c].values[k] = in.channels[c].values[held];
  }
  for (const auto& part : in.parts) {
    const double t = in.time_s[std::min(part.first_sample, in.size() - 1)] - t0;
    const auto idx = static_cast<std::size_t>(std::llround(t / dt));
    out.parts.push_back({part.label, std::min(idx, n - 1)});
  }
  return out;
}

CycleFacts cycle_analysis(const CycleTrace& trace, const Demand& d, double dt) {
  CycleFacts c;
  const std::size_t n = trace.size();
  double dist_m = 0, idle_s = 0, pos_j = 0, neg_j = 0, peak_w = -std::numeric_limits<double>::infinity(), vmax = 0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    dist_m += 0.5 * (trace.speed_mps[k] + trace.speed_mps[k + 1]) * dt;
    if (trace.speed_mps[k] == 0.0 && trace.speed_mps[k + 1] == 0.0) idle_s += dt;
  }
  for (double v : trace.speed_mps) vmax = std::max(vmax, v);
  c.at_wheels = d.wheel_power_kw.size() + 1 == n;
  if (c.at_wheels)
    for (double p : d.wheel_power_kw) {
      const double w = p * 1000.0;
      if (w > 0)
        pos_j += w * dt;
      else
        neg_j += w * dt;
      peak_w = std::max(peak_w, w);
    }
  const double duration = n ? trace.time_s.back() - trace.time_s.front() : 0.0;
  const double km = dist_m / 1000.0;
  c.distance_km = km;
  c.duration_s = duration;
  c.max_speed_kmh = vmax * 3.6;
  c.idle_time_pct = duration > 0 ? 100.0 * idle_s / duration : 0.0;
  if (c.at_wheels) {
    c.positive_propulsion_energy_wh_per_km = km > 0 ? pos_j / 3600.0 / km : 0.0;
    c.peak_power_kw = peak_w / 1000.0;
    c.average_positive_power_kw = duration > 0 ? pos_j / duration / 1000.0 : 0.0;
    c.negative_energy_wh_per_km = km > 0 ? neg_j / 3600.0 / km : 0.0;
    c.positive_propulsion_energy_kwh = pos_j / 3.6e6;
    c.negative_energy_kwh = neg_j / 3.6e6;
  }
  for (std::size_t i = 0; i < trace.parts.size(); ++i) {
    const std::size_t a = trace.parts[i].first_sample;
    const std::size_t b = i + 1 < trace.parts.size() ? trace.parts[i + 1].first_sample : n - 1;
    double m = 0;
    for (std::size_t k = a; k < b; ++k) m += 0.5 * (trace.speed_mps[k] + trace.speed_mps[k + 1]) * dt;
    c.parts.push_back({trace.parts[i].label, trace.time_s[a], m / 1000.0});
  }
  return c;
}

}  // namespace hevsim::kernel
