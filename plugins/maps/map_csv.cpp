// map.csv: a 2-D table (efficiency, BSFC, ...) read from a `row_axis\column_axis` matrix CSV,
// bilinear between nodes (exact at nodes), with ADVISOR-style axis scaling and optional mirroring
// of the motoring quadrant for negative torque. See docs/components.md.
//
// Scaling: the stored grid (x_i, y_j) -> (x_scale * x_i, y_scale * y_j); each value is multiplied
// by value_scale (1 by default: the values are kept; `hevsim calibrate` fits it for a motor map).
// For a speed x torque map this rescales a machine to a new rating: speed by x_scale, torque by
// y_scale, hence power (T * omega) by x_scale * y_scale.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <hevsim/components.hpp>
#include <hevsim/files.hpp>
#include <hevsim/limits.hpp>
#include <hevsim/plugin.hpp>
#include <hevsim/table.hpp>
#include <sstream>

namespace {

using hevsim::ConfigError;
using hevsim::Mark;

using hevsim::format_number;

/// "speed_rpm" -> {speed, rpm}; "input_torque_Nm" -> {input_torque, Nm}; no '_' -> {name, ""}.
hevsim::Map::Axis axis_from(const std::string& header, const std::vector<double>& v) {
  hevsim::Map::Axis a;
  const std::size_t u = header.rfind('_');
  if (u == std::string::npos || u == 0 || u + 1 == header.size()) {
    a.name = header;
  } else {
    a.name = header.substr(0, u);
    a.unit = header.substr(u + 1);
  }
  a.min = v.front();
  a.max = v.back();
  return a;
}

/// Line and 1-based character column of data cell (r, c) (c = 0 is the first value after the
/// row-axis cell), counting lines the way read_grid_csv does (blank lines skipped).
Mark cell_mark(const std::string& file, std::size_t r, std::size_t c) {
  std::string text, err;
  // Why the checked reader: the file was read once already, but may have been replaced since.
  if (!hevsim::read_regular_file(file, hevsim::limits::kDataFileBytes, "data files", text, err))
    return Mark{file, 0, 0};
  std::istringstream in(text);
  std::string line;
  int ln = 0;
  bool header_seen = false;
  std::size_t row = 0;
  auto blank = [](const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; };
  while (std::getline(in, line)) {
    ++ln;
    if (blank(line)) continue;
    if (!header_seen) {
      header_seen = true;
      continue;
    }
    if (row++ != r) continue;
    std::size_t pos = 0;
    for (std::size_t k = 0; k < c + 1; ++k) {
      const std::size_t comma = line.find(',', pos);
      if (comma == std::string::npos) return Mark{file, ln, 1};
      pos = comma + 1;
    }
    while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t')) ++pos;
    return Mark{file, ln, static_cast<int>(pos + 1)};
  }
  return Mark{file, 0, 0};
}

class CsvMap final : public hevsim::Map {
 public:
  struct Params {
    std::string file, quantity, out_of_range;
    double x_scale, y_scale, value_scale;
    bool mirror_negative_y;
  };
  static hevsim::Spec<Params> spec() {
    hevsim::Spec<Params> s;
    s.path("file", &Params::file, "Matrix CSV `row_axis\\column_axis` (relative to the file naming it).");
    s.choice("quantity", &Params::quantity, {"efficiency", "bsfc_g_per_kwh", "other"},
             "What the values are; `efficiency` values must lie in (0, 1], `bsfc_g_per_kwh` must be > 0.")
        .def("efficiency");
    s.choice("out_of_range", &Params::out_of_range, {"error", "clamp"},
             "Look-ups outside the axes: `error` stops the run, `clamp` holds the edge value and counts it.")
        .def("error")
        .reason("Failing loudly is the safe default; scenarios opt into clamping explicitly.");
    s.number("x_scale", &Params::x_scale, "", "Row-axis (speed) scale factor: stored x becomes x_scale * x.")
        .def(1.0)
        .gt(0)
        .le(1000)
        .reason("1 keeps the source map; power of a speed x torque map scales by x_scale * y_scale.");
    s.number("y_scale", &Params::y_scale, "", "Column-axis (torque) scale factor: stored y becomes y_scale * y.")
        .def(1.0)
        .gt(0)
        .le(1000)
        .reason("1 keeps the source map; power of a speed x torque map scales by x_scale * y_scale.");
    s.number("value_scale", &Params::value_scale, "",
             "Multiplies every value (an efficiency map scaled so that no value exceeds 1).")
        .def(1.0)
        .gt(0)
        .le(10)
        .reason("1 keeps the source map; `hevsim calibrate --fit motor_efficiency_scale` fits it from a test log.");
    s.boolean("mirror_negative_y", &Params::mirror_negative_y,
              "value(x, -y) = value(x, y) for a grid with no negative column-axis values (symmetric losses, "
              "as ADVISOR assumes for the generating quadrant).")
        .def(false);
    return s;
  }

  CsvMap(const Params& p, hevsim::Context&) : p_(p) {
    g_ = hevsim::read_grid_csv(p.file, Mark{p.file, 0, 0}, "file");
    hevsim::Diagnostics d;
    if (p.quantity == "efficiency" || p.quantity == "bsfc_g_per_kwh") {
      for (std::size_t r = 0; r < g_.rows.size(); ++r)
        for (std::size_t c = 0; c < g_.cols.size(); ++c) {
          const double v = g_.at(r, c);
          const bool bad = p.quantity == "efficiency" ? !(v > 0.0 && v <= 1.0) : !(v > 0.0);
          if (bad && d.size() < 20)
            d.error(cell_mark(p.file, r, c), "file",
                    p.quantity == "efficiency" ? "efficiency must lie in (0, 1] (got " + format_number(v) + ")"
                                               : "BSFC must be > 0 g/kWh (got " + format_number(v) + ")");
        }
    }
    if (p.mirror_negative_y && g_.cols.front() < 0)
      d.error(Mark{p.file, 1, 1}, "mirror_negative_y",
              "mirroring needs a grid without negative column-axis values; this grid has its own negative "
              "quadrant (got " +
                  g_.col_axis + " from " + format_number(g_.cols.front()) + ")");
    d.throw_if_any();
    if (p.value_scale != 1.0) {
      double top = 0;
      for (double& v : g_.values) top = std::max(top, v *= p.value_scale);
      if (p.quantity == "efficiency" && top > 1.0)
        throw ConfigError(Mark{p.file, 1, 1}, "value_scale",
                          "value_scale " + format_number(p.value_scale) + " lifts the largest efficiency to " +
                              format_number(top) + " (> 1); it must be <= " + format_number(p.value_scale / top) +
                              " for this map");
    }
    for (double& x : g_.rows) x *= p.x_scale;
    for (double& y : g_.cols) y *= p.y_scale;
    xa_ = axis_from(g_.row_axis, g_.rows);
    ya_ = axis_from(g_.col_axis, g_.cols);
    mirror_ = p.mirror_negative_y;
    if (mirror_) ya_.min = -ya_.max;
    row_index_ = hevsim::AxisIndex(g_.rows);
    col_index_ = hevsim::AxisIndex(g_.cols);
  }

  double at(double x, double y) const override {
    if (mirror_ && y < 0) y = -y;
    const bool xo = x < g_.rows.front() || x > g_.rows.back();
    const bool yo = y < g_.cols.front() || y > g_.cols.back();
    if (std::isnan(x) || std::isnan(y))
      throw hevsim::RuntimeError("map " + g_.file + ": look-up at NaN (got " + xa_.name + " " + format_number(x) +
                                 ", " + ya_.name + " " + format_number(y) + ")");
    if (xo || yo) {
      if (p_.out_of_range == "error") {
        const auto& a = xo ? xa_ : ya_;
        const double v = xo ? x : y;
        const double lo = xo ? g_.rows.front() : g_.cols.front(), hi = xo ? g_.rows.back() : g_.cols.back();
        throw hevsim::RuntimeError("map " + g_.file + ": " + a.name + " " + format_number(v) + " " + a.unit +
                                   " is outside the " + a.name + " axis [" + format_number(lo) + ", " +
                                   format_number(hi) + "] " + a.unit + " (out_of_range: error)");
      }
      ++clamps_;
      x = std::min(std::max(x, g_.rows.front()), g_.rows.back());
      y = std::min(std::max(y, g_.cols.front()), g_.cols.back());
    }
    const std::size_t i = row_index_.find(x), j = col_index_.find(y);
    const double tx = (x - g_.rows[i]) / (g_.rows[i + 1] - g_.rows[i]);
    const double ty = (y - g_.cols[j]) / (g_.cols[j + 1] - g_.cols[j]);
    const double a = (1 - ty) * g_.at(i, j) + ty * g_.at(i, j + 1);
    const double b = (1 - ty) * g_.at(i + 1, j) + ty * g_.at(i + 1, j + 1);
    return (1 - tx) * a + tx * b;
  }
  Axis x_axis() const override { return xa_; }
  Axis y_axis() const override { return ya_; }
  std::string quantity() const override { return p_.quantity; }
  std::size_t clamp_count() const override { return clamps_.load(); }

 private:
  Params p_;
  hevsim::Grid2D g_;
  hevsim::AxisIndex row_index_, col_index_;  // over g_.rows / g_.cols (set once g_ is final)
  Axis xa_, ya_;
  bool mirror_ = false;
  mutable std::atomic<std::size_t> clamps_{0};
};

}  // namespace

HEVSIM_PLUGIN(hevsim::Map, CsvMap, "map.csv",
              "2-D map from a matrix CSV: bilinear, axis scaling, negative-torque mirroring, clamp/error policy")
