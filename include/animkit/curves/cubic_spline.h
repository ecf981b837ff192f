#pragma once
// C2 interpolating cubic splines over non-uniform knots: natural (zero second derivative at
// both ends) and clamped (given end slopes). Both solve one O(n) tridiagonal system for the
// knot slopes m_i and return a HermiteSpline.
//
// C2 continuity at interior knot i, with r_i = 1/h_i and chord slope d_i = (p_{i+1}-p_i)/h_i:
//   r_{i-1} m_{i-1} + 2 (r_{i-1} + r_i) m_i + r_i m_{i+1} = 3 (r_{i-1} d_{i-1} + r_i d_i)
// Natural end: 2 m_0 + m_1 = 3 d_0 (and mirrored at the last knot); clamped end: m_0 given.
// The matrix is symmetric and strictly diagonally dominant, so Thomas needs no pivoting.
#include <Eigen/Core>

#include "animkit/curves/hermite_spline.h"

namespace animkit::curves {

/// Scratch of the slope solve (n doubles). Reusing one across builds avoids allocating and
/// first-touching fresh memory every time.
struct SplineWorkspace {
  Eigen::VectorXd scratch;
};

/// Knot slopes (n×dim) of the natural cubic spline through `values` (n×dim) at `times`.
/// Needs n >= 2 (two knots give the straight line). Throws InputError on bad input.
Eigen::MatrixXd natural_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values);

/// Knot slopes of the clamped cubic spline with first derivative `start_slope` at times[0] and
/// `end_slope` at times[n-1] (each 1×dim). Needs n >= 2.
Eigen::MatrixXd clamped_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const Eigen::RowVectorXd& start_slope, const Eigen::RowVectorXd& end_slope);

/// As above, writing into `slopes` (resized to n×dim; no allocation when already that size)
/// and using `workspace` for scratch.
void natural_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, Eigen::MatrixXd& slopes,
                           SplineWorkspace& workspace);
void clamped_spline_slopes(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                           const Eigen::RowVectorXd& start_slope, const Eigen::RowVectorXd& end_slope,
                           Eigen::MatrixXd& slopes, SplineWorkspace& workspace);

/// The natural cubic spline through (times[i], values.row(i)).
HermiteSpline natural_cubic_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                   Extrapolation extrapolation = Extrapolation::Clamp);

/// The clamped cubic spline through (times[i], values.row(i)) with the given end slopes.
HermiteSpline clamped_cubic_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                   const Eigen::RowVectorXd& start_slope, const Eigen::RowVectorXd& end_slope,
                                   Extrapolation extrapolation = Extrapolation::Clamp);

}  // namespace animkit::curves
