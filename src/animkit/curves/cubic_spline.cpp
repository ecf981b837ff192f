#include "animkit/curves/cubic_spline.h"

#include <cmath>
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

// Solves the slope system (see the header) by Thomas' algorithm. Interior rows are computed on
// the fly from 1/h; end rows are natural (2 m + m' = 3 d) unless a clamped slope is given. The
// forward sweep writes the modified right-hand side into `m`, the back substitution overwrites
// it with the slopes, so the only scratch arrays are 1/h and the inverse pivots.
void solve_slopes(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const Eigen::RowVectorXd* start,
                  const Eigen::RowVectorXd* end, Eigen::MatrixXd& m, SplineWorkspace& ws) {
  const Eigen::Index n = t.size(), dim = y.cols();
  ws.inv_h.resize(n - 1);
  ws.inv_pivot.resize(n);
  double* r = ws.inv_h.data();
  double* inv_beta = ws.inv_pivot.data();
  for (Eigen::Index i = 0; i + 1 < n; ++i) r[i] = 1.0 / (t[i + 1] - t[i]);

  // Factorisation (shared by all columns). Row 0: natural [2r0, r0 | 3 r0 d0], clamped [1, 0 | m0].
  const double b0 = start ? 1.0 : 2.0 * r[0], c0 = start ? 0.0 : r[0];
  const double a_last = end ? 0.0 : r[n - 2], b_last = end ? 1.0 : 2.0 * r[n - 2];
  inv_beta[0] = 1.0 / b0;
  double c_prev = c0;  // super-diagonal of the previous row
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    const double a = r[i - 1];
    inv_beta[i] = 1.0 / (2.0 * (r[i - 1] + r[i]) - a * c_prev * inv_beta[i - 1]);
    c_prev = r[i];
  }
  inv_beta[n - 1] = 1.0 / (b_last - a_last * c_prev * inv_beta[n - 2]);

  m.resize(n, dim);
  for (Eigen::Index k = 0; k < dim; ++k) {
    const double* p = y.col(k).data();
    double* x = m.col(k).data();
    // Forward sweep: x_i = rhs_i - a_i / beta_{i-1} * x_{i-1}, with 3 r^2 (p_{i+1} - p_i) = 3 r d.
    double e_prev = 3.0 * r[0] * r[0] * (p[1] - p[0]);  // 3 r_{i-1} d_{i-1}
    x[0] = start ? (*start)[k] : e_prev;
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
      const double e = 3.0 * r[i] * r[i] * (p[i + 1] - p[i]);
      x[i] = e_prev + e - r[i - 1] * inv_beta[i - 1] * x[i - 1];
      e_prev = e;
    }
    x[n - 1] = (end ? (*end)[k] : e_prev) - a_last * inv_beta[n - 2] * x[n - 2];
    // Back substitution: x_i = (x_i - c_i x_{i+1}) / beta_i, c_i = r_i except clamped row 0.
    x[n - 1] *= inv_beta[n - 1];
    for (Eigen::Index i = n - 2; i >= 1; --i) x[i] = (x[i] - r[i] * x[i + 1]) * inv_beta[i];
    x[0] = (x[0] - c0 * x[1]) * inv_beta[0];
  }
  // Knots closer than the reciprocal can represent overflow 1/h: report instead of returning NaN.
  if (!m.allFinite()) detail::fail("knots", "knot spacing too small or values too large: spline slopes are not finite");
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
