#pragma once
// Table helpers shared by the shaft-level components (plugin-internal): curves files read by
// column name, speed axes in rad/s, piecewise-linear look-ups.
#include <cmath>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <string>
#include <vector>

namespace hevsim_shaft {

constexpr double kRpmPerRadS = 30.0 / M_PI;

/// Piecewise-linear through (x, y); beyond the ends extrapolated along the end segments, or held.
inline double linear(const std::vector<double>& x, const std::vector<double>& y, double xq, bool extrapolate) {
  if (!extrapolate) return hevsim::interp1(x, y, xq);
  const std::size_t i = hevsim::find_interval(x, xq);
  return y[i] + (xq - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i]);
}

/// A column of a curves table by name, with an error naming the columns there are.
inline const std::vector<double>& column(const hevsim::CsvTable& t, const std::string& name, const std::string& key) {
  const int i = t.index(name);
  if (i < 0) {
    std::string have;
    for (const auto& h : t.header) have += (have.empty() ? "" : ", ") + h;
    throw hevsim::ConfigError(hevsim::Mark{t.file, 1, 1}, key,
                              "no column '" + name + "' in the header (got " + have + ")");
  }
  return t.columns[static_cast<std::size_t>(i)];
}

/// An axis column strictly increasing, at least two rows.
inline void check_axis(const hevsim::CsvTable& t, const std::vector<double>& s, const std::string& key,
                       const char* what = "speeds") {
  if (s.size() < 2)
    throw hevsim::ConfigError(hevsim::Mark{t.file, 1, 1}, key,
                              "needs at least two rows (got " + std::to_string(s.size()) + ")");
  for (std::size_t r = 1; r < s.size(); ++r)
    if (!(s[r] > s[r - 1]))
      throw hevsim::ConfigError(hevsim::Mark{t.file, t.lines[r], 1}, key,
                                std::string(what) + " must be strictly increasing (got " + hevsim::format_number(s[r]) +
                                    " after " + hevsim::format_number(s[r - 1]) + ")");
}

/// The speed column of a curves file in rad/s (speed_unit rad_s or rpm), checked as an axis.
inline std::vector<double> speed_axis(const hevsim::CsvTable& t, const std::string& name, const std::string& unit) {
  std::vector<double> w = column(t, name, "speed_column");
  const double to_rad = unit == "rpm" ? 1.0 / kRpmPerRadS : 1.0;
  for (double& x : w) x *= to_rad;
  check_axis(t, w, "speed_column");
  return w;
}

}  // namespace hevsim_shaft
