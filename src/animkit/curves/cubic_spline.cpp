#include "animkit/curves/cubic_spline.h"

#include <cmath>
#include <limits>
#include <vector>
#include <utility>

namespace animkit::curves {

namespace {

void check_inputs(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, const char* what) {
  validate_knots({times.data(), static_cast<std::size_t>(times.size())}, 2, what);
  validate_values(values, times.size(), "values");
}

void check_slope(const Eigen::RowVectorXd& slope, Eigen::Index dim, const char* name) {
  if (slope.size() != dim)
    detail::fail(name, std::to_string(slope.size()) + " entries for values of dimension " + std::to_string(dim));
  if (!slope.allFinite()) detail::fail(name, "end slope is not finite");
}

// Solves the slope system (see the header) by Thomas' algorithm in two passes: a forward pass
// that computes 1/h, the pivots and the forward-eliminated right-hand sides together, and back
// substitution. End rows are natural (2 m + m' = 3 d) unless a clamped slope is given.
//
// Speed: the textbook pivot recurrence beta_i = b_i - a_i c_{i-1} / beta_{i-1} puts a division
// on the loop-carried chain (~20 cycles per knot). Instead we carry the leading principal minors
// theta_i = b_i theta_{i-1} - a_i c_{i-1} theta_{i-2} (multiply and subtract only) and take
// 1/beta_i = theta_{i-1} / theta_i off the chain; theta is rescaled when it leaves
// [1e-150, 1e150] (scaling both minors keeps their ratio). `x` holds d'_i / beta_i and the
// scratch g_i = c_i / beta_i, so back substitution is the two-operation x_i -= g_i x_{i+1}.
// Dim is the compile-time column count (1, the common scalar track) or 0 for dynamic.
template <int Dim>
void solve_slopes_impl(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const Eigen::RowVectorXd* start,
                       const Eigen::RowVectorXd* end, Eigen::MatrixXd& m, SplineWorkspace& ws) {
  const Eigen::Index n = t.size(), dim = Dim ? Dim : y.cols();
  ws.scratch.resize(n);
  m.resize(n, dim);
  double* g = ws.scratch.data();
  const double* tt = t.data();
  const double* p = y.data();
  double* x = m.data();
  constexpr int kMaxInline = 8;  // columns kept in registers/stack; more go to a heap buffer
  double dp_small[kMaxInline], e_small[kMaxInline];
  std::vector<double> dp_big, e_big;
  if (dim > kMaxInline) dp_big.resize(dim), e_big.resize(dim);
  double* dp = dim > kMaxInline ? dp_big.data() : dp_small;    // d'_{i-1} per column
  double* e_prev = dim > kMaxInline ? e_big.data() : e_small;  // 3 r_{i-1} d_{i-1} per column

  // Row 0: natural [2r0, r0 | 3 r0 d0], clamped [1, 0 | m0]; the last row mirrored.
  double r_prev = 1.0 / (tt[1] - tt[0]);
  const double r_last = 1.0 / (tt[n - 1] - tt[n - 2]);
  const double b0 = start ? 1.0 : 2.0 * r_prev, c0 = start ? 0.0 : r_prev;
  const double a_last = end ? 0.0 : r_last, b_last = end ? 1.0 : 2.0 * r_last;
  double th2 = 1.0, th1 = b0, inv_beta_prev = 1.0 / b0, c_prev = c0;
  g[0] = c0 * inv_beta_prev;
  for (Eigen::Index k = 0; k < dim; ++k) {
    e_prev[k] = 3.0 * r_prev * r_prev * (p[k * n + 1] - p[k * n]);
    dp[k] = start ? (*start)[k] : e_prev[k];
    x[k * n] = dp[k] * inv_beta_prev;
  }
  // Rare: only when the minors drift out of [1e-150, 1e150]. False if the system is singular.
  auto rescale = [&](double th) {
    if (!std::isfinite(th) || th == 0.0) return false;
    th2 *= 1.0 / th;
    th1 = 1.0;
    return true;
  };
  bool ok = true;
  for (Eigen::Index i = 1; i + 1 < n && ok; ++i) {
    const double r = 1.0 / (tt[i + 1] - tt[i]);
    const double th = 2.0 * (r_prev + r) * th1 - (r_prev * c_prev) * th2;
    const double inv_beta = th1 / th;
    const double l = r_prev * inv_beta_prev;
    for (Eigen::Index k = 0; k < dim; ++k) {
      const double e = 3.0 * r * r * (p[k * n + i + 1] - p[k * n + i]);
      dp[k] = (e_prev[k] + e) - l * dp[k];
      x[k * n + i] = dp[k] * inv_beta;
      e_prev[k] = e;
    }
    g[i] = r * inv_beta;
    th2 = th1;
    th1 = th;
    if (!(std::abs(th) < 1e150 && std::abs(th) > 1e-150)) ok = rescale(th);
    r_prev = r;
    c_prev = r;
    inv_beta_prev = inv_beta;
  }
  if (!ok) detail::fail("knots", "knot spacing too small or too large: the spline system is singular");
  {
    const Eigen::Index i = n - 1;
    const double th = b_last * th1 - (a_last * c_prev) * th2;
    const double inv_beta = th1 / th;
    const double l = a_last * inv_beta_prev;
    for (Eigen::Index k = 0; k < dim; ++k) {
      const double rhs = end ? (*end)[k] : e_prev[k];
      x[k * n + i] = (rhs - l * dp[k]) * inv_beta;
    }
  }
  for (Eigen::Index k = 0; k < dim; ++k) {
    double* xk = x + k * n;
    for (Eigen::Index i = n - 2; i >= 0; --i) xk[i] -= g[i] * xk[i + 1];
  }
  // Knots closer than the reciprocal can represent overflow 1/h: report instead of returning NaN.
  if (!m.allFinite()) detail::fail("knots", "knot spacing too small or values too large: spline slopes are not finite");
}

void solve_slopes(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const Eigen::RowVectorXd* start,
                  const Eigen::RowVectorXd* end, Eigen::MatrixXd& m, SplineWorkspace& ws) {
  if (y.cols() == 1)
    solve_slopes_impl<1>(t, y, start, end, m, ws);
  else
    solve_slopes_impl<0>(t, y, start, end, m, ws);
}

}  // namespace

void natural_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, Eigen::MatrixXd& slopes,
                           SplineWorkspace& workspace) {
  check_inputs(times, values, "a natural cubic spline");
  solve_slopes(times, values, nullptr, nullptr, slopes, workspace);
}

void clamped_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                           const Eigen::RowVectorXd& start_slope, const Eigen::RowVectorXd& end_slope,
                           Eigen::MatrixXd& slopes, SplineWorkspace& workspace) {
  check_inputs(times, values, "a clamped cubic spline");
  check_slope(start_slope, values.cols(), "start_slope");
  check_slope(end_slope, values.cols(), "end_slope");
  solve_slopes(times, values, &start_slope, &end_slope, slopes, workspace);
}

Eigen::MatrixXd natural_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values) {
  Eigen::MatrixXd m;
  SplineWorkspace ws;
  natural_spline_slopes(times, values, m, ws);
  return m;
}

Eigen::MatrixXd clamped_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const Eigen::RowVectorXd& start_slope, const Eigen::RowVectorXd& end_slope) {
  Eigen::MatrixXd m;
  SplineWorkspace ws;
  clamped_spline_slopes(times, values, start_slope, end_slope, m, ws);
  return m;
}

HermiteSpline natural_cubic_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                   Extrapolation extrapolation) {
  return HermiteSpline(times, values, natural_spline_slopes(times, values), extrapolation);
}

HermiteSpline clamped_cubic_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                   const Eigen::RowVectorXd& start_slope, const Eigen::RowVectorXd& end_slope,
                                   Extrapolation extrapolation) {
  return HermiteSpline(times, values, clamped_spline_slopes(times, values, start_slope, end_slope), extrapolation);
}

}  // namespace animkit::curves
