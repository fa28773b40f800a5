// The linear algebra of `hevsim calibrate` (the only Eigen user; kernel/calibrate.hpp has none).
//
// Bounded least squares, min ||X x - y||^2 s.t. x >= l: with z = x - l and b = y - X l it is the
// non-negative problem min ||X z - b||^2, z >= 0, solved by the Lawson-Hanson active-set method:
// the free set P grows by the coordinate with the largest gradient w = X^T (b - X z) while some
// w_j > 0 outside P; each least-squares step on P that leaves the feasible set is cut back to its
// boundary and the coordinates that reached zero leave P. At the end (Kuhn-Tucker): z_j > 0 and
// w_j = 0 on P, z_j = 0 and w_j <= 0 outside. Columns are scaled to unit norm first (z_j >= 0 is
// unchanged by a positive scale), which keeps the tolerances meaningful.
// Standard errors (on the free set F, given the active set): Cov = sigma^2 (X_F^T X_F)^-1 with
// sigma^2 = rss / (N - |F|), the usual OLS estimate for independent errors of equal variance.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "calibrate/calibrate.hpp"

namespace hevsim::kernel {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd design_matrix(const LinearDesign& d) {
  const std::size_t m = d.y.size(), p = d.columns.size();
  MatrixXd x(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(p));
  for (std::size_t j = 0; j < p; ++j) {
    if (d.columns[j].size() != m) throw InputError("calibrate: column '" + d.names[j] + "' has the wrong length");
    for (std::size_t i = 0; i < m; ++i) x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = d.columns[j][i];
  }
  return x;
}

/// Least squares on the columns in `set` (full column rank assumed: checked before).
VectorXd solve_on(const MatrixXd& a, const VectorXd& b, const std::vector<Eigen::Index>& set) {
  MatrixXd sub(a.rows(), static_cast<Eigen::Index>(set.size()));
  for (std::size_t k = 0; k < set.size(); ++k) sub.col(static_cast<Eigen::Index>(k)) = a.col(set[k]);
  return sub.colPivHouseholderQr().solve(b);
}

/// Lawson-Hanson active-set solution z >= 0 of min ||a z - b||^2; `free` gets the final free set P.
VectorXd lawson_hanson(const MatrixXd& a, const VectorXd& b, std::vector<bool>& free) {
  const Eigen::Index m = a.rows(), pn = a.cols();
  VectorXd z = VectorXd::Zero(pn);
  free.assign(static_cast<std::size_t>(pn), false);
  const double tol = 1e-12 * std::max(1.0, (a.transpose() * b).cwiseAbs().maxCoeff()) *
                     static_cast<double>(std::max<Eigen::Index>(m, pn));
  for (int outer = 0; outer < 10 * static_cast<int>(pn) + 10; ++outer) {
    const VectorXd w = a.transpose() * (b - a * z);
    Eigen::Index t = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < pn; ++j)
      if (!free[static_cast<std::size_t>(j)] && w(j) > best) {
        best = w(j);
        t = j;
      }
    if (t < 0) break;
    free[static_cast<std::size_t>(t)] = true;
    for (int inner = 0; inner < 10 * static_cast<int>(pn) + 10; ++inner) {
      std::vector<Eigen::Index> set;
      for (Eigen::Index j = 0; j < pn; ++j)
        if (free[static_cast<std::size_t>(j)]) set.push_back(j);
      if (set.empty()) break;
      const VectorXd sp = solve_on(a, b, set);
      VectorXd s = VectorXd::Zero(pn);
      for (std::size_t k = 0; k < set.size(); ++k) s(set[k]) = sp(static_cast<Eigen::Index>(k));
      bool feasible = true;
      for (Eigen::Index j : set) feasible = feasible && s(j) > 0;
      if (feasible) {
        z = s;
        break;
      }
      // Step from z towards s only as far as the first coordinate that reaches zero.
      double alpha = 1.0;
      for (Eigen::Index j : set)
        if (s(j) <= 0) alpha = std::min(alpha, z(j) / (z(j) - s(j)));
      z += alpha * (s - z);
      for (Eigen::Index j : set)
        if (z(j) <= 1e-15 * std::max(1.0, z.cwiseAbs().maxCoeff())) {
          z(j) = 0;
          free[static_cast<std::size_t>(j)] = false;
        }
    }
  }
  return z;
}

}  // namespace

std::vector<std::vector<std::size_t>> unidentifiable(const LinearDesign& d) {
  std::vector<std::vector<std::size_t>> groups;
  MatrixXd x = design_matrix(d);
  const Eigen::Index p = x.cols();
  std::vector<Eigen::Index> live;
  for (Eigen::Index j = 0; j < p; ++j) {
    const double n = x.col(j).norm();
    if (!(n > 0) || !std::isfinite(n)) {
      groups.push_back({static_cast<std::size_t>(j)});
    } else {
      x.col(j) /= n;
      live.push_back(j);
    }
  }
  if (live.size() < 2) return groups;
  MatrixXd xl(x.rows(), static_cast<Eigen::Index>(live.size()));
  for (std::size_t k = 0; k < live.size(); ++k) xl.col(static_cast<Eigen::Index>(k)) = x.col(live[k]);
  // Why the SVD: its right singular vectors of (near) zero singular values name the columns that
  // combine to nothing, i.e. the parameters the data cannot tell apart.
  Eigen::JacobiSVD<MatrixXd> svd(xl, Eigen::ComputeThinV);
  const VectorXd& s = svd.singularValues();
  const double tol = 1e-9 * s(0);
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    if (s(k) > tol) continue;
    std::vector<std::size_t> g;
    const VectorXd v = svd.matrixV().col(k);
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (std::fabs(v(i)) > 1e-6) g.push_back(static_cast<std::size_t>(live[static_cast<std::size_t>(i)]));
    groups.push_back(g);
  }
  return groups;
}

LinearFit bounded_least_squares(const LinearDesign& d) {
  const std::size_t p = d.columns.size();
  const MatrixXd x0 = design_matrix(d);
  const Eigen::Index m = x0.rows(), pn = x0.cols();
  if (static_cast<std::size_t>(m) <= p)
    throw CalibrationError("calibrate: " + std::to_string(m) + " samples for " + std::to_string(p) +
                           " parameters: too few");
  VectorXd y(m), lower(pn), scale(pn);
  for (Eigen::Index i = 0; i < m; ++i) y(i) = d.y[static_cast<std::size_t>(i)];
  for (Eigen::Index j = 0; j < pn; ++j) lower(j) = d.lower[static_cast<std::size_t>(j)];
  MatrixXd a = x0;
  for (Eigen::Index j = 0; j < pn; ++j) {
    scale(j) = a.col(j).norm();
    a.col(j) /= scale(j);
  }
  const VectorXd b = y - x0 * lower;
  std::vector<bool> free;
  const VectorXd z = lawson_hanson(a, b, free);
  LinearFit f;
  f.x.resize(p);
  f.standard_error.assign(p, std::numeric_limits<double>::quiet_NaN());
  f.at_bound.assign(p, true);
  const VectorXd r = b - a * z;
  f.rss = r.squaredNorm();
  std::vector<Eigen::Index> set;
  for (Eigen::Index j = 0; j < pn; ++j) {
    const std::size_t u = static_cast<std::size_t>(j);
    // Why max with 0: a coordinate left at zero is exactly on its bound, never below it.
    f.x[u] = lower(j) + std::max(0.0, z(j)) / scale(j);
    if (free[u] && z(j) > 0) {
      f.at_bound[u] = false;
      set.push_back(j);
    }
  }
  f.dof = static_cast<std::size_t>(m) - set.size();
  if (!set.empty()) {
    MatrixXd sub(m, static_cast<Eigen::Index>(set.size()));
    for (std::size_t k = 0; k < set.size(); ++k) sub.col(static_cast<Eigen::Index>(k)) = a.col(set[k]);
    const double sigma2 = f.rss / static_cast<double>(f.dof);
    const MatrixXd cov = sigma2 * (sub.transpose() * sub).inverse();
    for (std::size_t k = 0; k < set.size(); ++k)
      f.standard_error[static_cast<std::size_t>(set[k])] =
          std::sqrt(cov(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k))) / scale(set[k]);
  }
  return f;
}

std::vector<std::vector<double>> parameter_correlation(const std::vector<std::vector<double>>& jac) {
  const std::size_t p = jac.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<double>> out(p, std::vector<double>(p, nan));
  if (p == 0) return out;
  const Eigen::Index m = static_cast<Eigen::Index>(jac[0].size());
  std::vector<Eigen::Index> live;
  for (std::size_t j = 0; j < p; ++j) {
    double n = 0;
    for (double v : jac[j]) n += v * v;
    if (n > 0 && std::isfinite(n)) live.push_back(static_cast<Eigen::Index>(j));
  }
  if (live.empty()) return out;
  MatrixXd x(m, static_cast<Eigen::Index>(live.size()));
  for (std::size_t c = 0; c < live.size(); ++c)
    for (Eigen::Index i = 0; i < m; ++i)
      x(i, static_cast<Eigen::Index>(c)) = jac[static_cast<std::size_t>(live[c])][static_cast<std::size_t>(i)];
  const MatrixXd jtj = x.transpose() * x;
  Eigen::FullPivLU<MatrixXd> lu(jtj);
  if (!lu.isInvertible()) return out;
  const MatrixXd cov = lu.inverse();
  for (std::size_t a = 0; a < live.size(); ++a)
    for (std::size_t b = 0; b < live.size(); ++b) {
      const auto ia = static_cast<Eigen::Index>(a), ib = static_cast<Eigen::Index>(b);
      out[static_cast<std::size_t>(live[a])][static_cast<std::size_t>(live[b])] =
          cov(ia, ib) / std::sqrt(cov(ia, ia) * cov(ib, ib));
    }
  return out;
}

ScalarFit fit_scalar(const std::function<std::vector<double>(double)>& model, const std::vector<double>& y,
                     double start, double lo, double hi) {
  const Eigen::Index m = static_cast<Eigen::Index>(y.size());
  if (m < 2) throw CalibrationError("calibrate: " + std::to_string(m) + " samples: too few for a fit");
  const VectorXd yv = Eigen::Map<const VectorXd>(y.data(), m);
  auto eval = [&](double s) {
    const std::vector<double> e = model(s);
    return VectorXd(Eigen::Map<const VectorXd>(e.data(), m));
  };
  ScalarFit f;
  double s = std::min(hi, std::max(lo, start));
  double jtj = 0;
  for (int it = 0; it < 60; ++it) {
    f.iterations = it + 1;
    const double h = 1e-6 * std::max(std::fabs(s), 1e-3);
    // Why one-sided at the bounds: the model may not exist outside [lo, hi] (efficiency > 1).
    const double s1 = std::min(hi, s + h), s0 = std::max(lo, s - h);
    const VectorXd jac = (eval(s1) - eval(s0)) / (s1 - s0);
    const VectorXd r = yv - eval(s);
    jtj = jac.squaredNorm();
    if (!(jtj > 0))
      throw CalibrationError(
          "calibrate: the log does not depend on the fitted parameter (zero sensitivity): not identifiable");
    const double step = jac.dot(r) / jtj;
    const double next = std::min(hi, std::max(lo, s + step));
    const bool done = std::fabs(next - s) <= 1e-12 * std::max(1.0, std::fabs(s));
    s = next;
    if (done) break;
  }
  const VectorXd r = yv - eval(s);
  f.value = s;
  f.rss = r.squaredNorm();
  f.at_bound = s <= lo || s >= hi;
  f.standard_error =
      f.at_bound ? std::numeric_limits<double>::quiet_NaN() : std::sqrt(f.rss / static_cast<double>(m - 1) / jtj);
  return f;
}

}  // namespace hevsim::kernel
