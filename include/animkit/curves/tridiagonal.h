#pragma once
// Tridiagonal linear systems by the Thomas algorithm (LU without pivoting, O(n)).
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "animkit/curves/knots.h"

namespace animkit::curves {

/// Solves A X = D for tridiagonal A with sub-diagonal `a` (a[0] unused), diagonal `b` and
/// super-diagonal `c` (c[n-1] unused), all of length n; D is n×k (k right-hand sides share one
/// factorisation). No pivoting: meant for diagonally dominant or SPD matrices such as spline
/// systems. Throws InputError on mismatched sizes or a zero/non-finite pivot.
template <class S>
Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> solve_tridiagonal(
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& a, const Eigen::Matrix<S, Eigen::Dynamic, 1>& b,
    const Eigen::Matrix<S, Eigen::Dynamic, 1>& c, const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>& d) {
  const Eigen::Index n = b.size();
  if (n == 0) detail::fail("tridiagonal", "empty system");
  if (a.size() != n || c.size() != n || d.rows() != n)
    detail::fail("tridiagonal", "sizes differ: a " + std::to_string(a.size()) + ", b " + std::to_string(n) + ", c " +
                                    std::to_string(c.size()) + ", rhs rows " + std::to_string(d.rows()));
  // Forward sweep: inv_beta[i] = 1 / (pivot of row i); the multipliers are a[i] * inv_beta[i-1].
  Eigen::Matrix<S, Eigen::Dynamic, 1> inv_beta(n);
  S beta = b[0];
  for (Eigen::Index i = 0;; ++i) {
    if (!(std::abs(beta) > S(0)) || !std::isfinite(beta))
      detail::fail("tridiagonal", "zero or non-finite pivot at row " + std::to_string(i));
    inv_beta[i] = S(1) / beta;
    if (i + 1 == n) break;
    beta = b[i + 1] - a[i + 1] * c[i] * inv_beta[i];
  }
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> x = d;
  for (Eigen::Index k = 0; k < x.cols(); ++k) {
    S* xk = x.col(k).data();
    for (Eigen::Index i = 1; i < n; ++i) xk[i] -= a[i] * inv_beta[i - 1] * xk[i - 1];
    xk[n - 1] *= inv_beta[n - 1];
    for (Eigen::Index i = n - 2; i >= 0; --i) xk[i] = (xk[i] - c[i] * xk[i + 1]) * inv_beta[i];
  }
  return x;
}

}  // namespace animkit::curves
