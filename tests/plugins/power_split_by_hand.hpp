#pragma once
// MODEL.md's equations for the power-split (data/components/power_split_prius_example), written
// out for tests/plugins/test_power_split.cpp: the data files read by a parser of the test's own
// and the physics evaluated by hand, never by the code under test.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace power_split_by_hand {

inline const std::string kData = std::string(HEVSIM_SOURCE_DIR) + "/data/components/power_split_prius_example/";

/// A CSV of the data folder read here (not by hevsim's readers): '#' lines skipped; a matrix file
/// (`row\col` header) gives its axes and values, a plain one its columns.
struct Csv {
  std::vector<std::string> head;
  std::vector<std::vector<double>> rows;
  explicit Csv(const std::string& name) {
    std::ifstream in(kData + name);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::stringstream ss(line);
      std::string cell;
      std::vector<std::string> cells;
      while (std::getline(ss, cell, ',')) cells.push_back(cell);
      if (head.empty()) {
        head = cells;
        continue;
      }
      std::vector<double> r;
      for (const auto& c : cells) r.push_back(std::stod(c));
      rows.push_back(r);
    }
  }
  std::vector<double> col(std::size_t c) const {
    std::vector<double> out;
    for (const auto& r : rows) out.push_back(r[c]);
    return out;
  }
};

/// Piecewise linear (held at the ends, or extrapolated along the end segments).
inline double lerp(const std::vector<double>& x, const std::vector<double>& y, double q, bool extrapolate = false) {
  if (!extrapolate) q = std::clamp(q, x.front(), x.back());
  std::size_t i = 0;
  while (i + 2 < x.size() && q >= x[i + 1]) ++i;
  return y[i] + (q - x[i]) / (x[i + 1] - x[i]) * (y[i + 1] - y[i]);
}

/// Bilinear on a matrix CSV at (row value x, column value y); below the first column the first
/// cell's line continues (MODEL.md: the fuel flow below 8.5 N m).
inline double bilinear(const Csv& m, double x, double y) {
  std::vector<double> xs = m.col(0), ys;
  for (std::size_t j = 1; j < m.head.size(); ++j) ys.push_back(std::stod(m.head[j]));
  std::size_t i = 0, j = 0;
  while (i + 2 < xs.size() && x >= xs[i + 1]) ++i;
  while (j + 2 < ys.size() && y >= ys[j + 1]) ++j;
  const double a = (x - xs[i]) / (xs[i + 1] - xs[i]), b = (y - ys[j]) / (ys[j + 1] - ys[j]);
  auto v = [&](std::size_t r, std::size_t c) { return m.rows[r][c + 1]; };
  return (1 - a) * ((1 - b) * v(i, j) + b * v(i, j + 1)) + a * ((1 - b) * v(i + 1, j) + b * v(i + 1, j + 1));
}

/// MODEL.md's figures.
constexpr double kMass = 1368, kRho = 1.2, kCdA = 0.30 * 1.746, kCrr = 0.009, kG = 9.81, kRw = 0.287, kFd = 3.93;
constexpr double kAxle = 1.6 + 8.0 * 1368 / 2000, kR = 78, kS = 30, kLhv = 42.6, kAcc = 0.7;

/// What MODEL.md says about engine point (w_e, T_e) in an interval of mean speed v and
/// acceleration a: every speed, torque and power, or infeasible.
struct Hand {
  bool feasible = true;
  double w1 = 0, t1 = 0, p1 = 0, w2 = 0, t2 = 0, p2 = 0, fuel_kw = 0, friction_kw = 0;
};
inline Hand by_hand(double v, double a, double we, double te) {
  static const Csv fuel("engine_fuel_g_per_s.csv"), elim("engine_torque_limits.csv"), e1("mg1_efficiency.csv"),
      l1("mg1_torque_limits.csv"), e2("mg2_efficiency.csv"), l2("mg2_torque_limits.csv");
  Hand h;
  const double F = kMass * a + 0.5 * kRho * kCdA * v * v + (v > 0 ? kMass * kG * kCrr : 0.0);
  const double tw = F * kRw + (v > 0 ? kAxle : 0.0);
  const double share = tw < 0 ? lerp({0, 10, 60}, {0.8, 0.4, 0.1}, v / 0.44704) : 0.0;
  const double tr = (1 - share) * tw / kFd;
  h.friction_kw = -share * tw * (v / kRw) / 1000.0;
  const double wr = v / kRw * kFd;
  h.w2 = wr;
  h.w1 = ((kR + kS) * we - kR * wr) / kS;
  h.t1 = -kS / (kR + kS) * te;
  h.t2 = tr - kR / (kR + kS) * te;
  // Limits: the engine (running 1200-4000 rpm, 0 .. full throttle), MG1, MG2 (maps and curves).
  if (we > 0 && (we < 1200 * M_PI / 30 - 1e-9 || we > 4000 * M_PI / 30 + 1e-9 || te < 0 ||
                 te > lerp(elim.col(0), elim.col(1), we)))
    h.feasible = false;
  if (std::fabs(h.w1) > 5500 * M_PI / 30 + 1e-6 || std::fabs(h.t1) > lerp(l1.col(0), l1.col(1), h.w1))
    h.feasible = false;
  const double t2max = h.t2 < 0 && wr > 0 ? -lerp(l2.col(0), l2.col(2), wr) : lerp(l2.col(0), l2.col(1), wr);
  if (wr > 628.3185307 || std::fabs(h.t2) > t2max) h.feasible = false;
  if (!h.feasible) return h;
  auto elec = [](double t, double w, double eta) { return (t * w >= 0 ? t * w / eta : t * w * eta) / 1000.0; };
  h.p1 = h.t1 == 0 || h.w1 == 0 ? 0.0 : elec(h.t1, h.w1, bilinear(e1, h.w1, h.t1));
  h.p2 = h.t2 == 0 || wr == 0 ? 0.0 : elec(h.t2, wr, bilinear(e2, wr, h.t2));
  h.fuel_kw = we > 0 ? bilinear(fuel, we, te) * kLhv : 0.0;
  return h;
}

}  // namespace power_split_by_hand
