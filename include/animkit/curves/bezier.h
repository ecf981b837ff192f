#pragma once
// Cubic Bézier segments: a 4×dim matrix of control points (one row per point, fixed or dynamic
// dim), evaluated on the local parameter u in [0, 1]. Header-only, templated on the scalar.
// Conversions to/from Hermite form take the segment duration h because Hermite tangents here
// are time derivatives: b1 = p0 + h m0 / 3, b2 = p1 - h m1 / 3.
#include <Eigen/Core>
#include <utility>

namespace animkit::curves {

template <class Derived>
using BezierRow = Eigen::Matrix<typename Derived::Scalar, 1, Derived::ColsAtCompileTime>;
template <class Derived>
using BezierControls = Eigen::Matrix<typename Derived::Scalar, 4, Derived::ColsAtCompileTime>;

/// Point B(u) of the cubic with control rows B.row(0..3) (Bernstein form).
template <class Derived>
BezierRow<Derived> bezier_point(const Eigen::MatrixBase<Derived>& B, typename Derived::Scalar u) {
  using S = typename Derived::Scalar;
  const S v = S(1) - u;
  return (v * v * v) * B.row(0) + (S(3) * v * v * u) * B.row(1) + (S(3) * v * u * u) * B.row(2) +
         (u * u * u) * B.row(3);
}

/// dB/du: a quadratic Bézier on the control-point differences, times 3.
template <class Derived>
BezierRow<Derived> bezier_derivative(const Eigen::MatrixBase<Derived>& B, typename Derived::Scalar u) {
  using S = typename Derived::Scalar;
  const S v = S(1) - u;
  return S(3) *
         ((v * v) * (B.row(1) - B.row(0)) + (S(2) * v * u) * (B.row(2) - B.row(1)) + (u * u) * (B.row(3) - B.row(2)));
}

/// d²B/du²: a line on the second differences, times 6.
template <class Derived>
BezierRow<Derived> bezier_second_derivative(const Eigen::MatrixBase<Derived>& B, typename Derived::Scalar u) {
  using S = typename Derived::Scalar;
  return S(6) * ((S(1) - u) * (B.row(2) - S(2) * B.row(1) + B.row(0)) + u * (B.row(3) - S(2) * B.row(2) + B.row(1)));
}

/// de Casteljau split at u: `left` covers [0, u] and `right` [u, 1] of the original, each
/// reparameterised to [0, 1]. left.row(3) == right.row(0) == bezier_point(B, u).
template <class Derived>
std::pair<BezierControls<Derived>, BezierControls<Derived>> bezier_split(const Eigen::MatrixBase<Derived>& B,
                                                                         typename Derived::Scalar u) {
  using Row = BezierRow<Derived>;
  const Row p01 = B.row(0) + u * (B.row(1) - B.row(0));
  const Row p12 = B.row(1) + u * (B.row(2) - B.row(1));
  const Row p23 = B.row(2) + u * (B.row(3) - B.row(2));
  const Row p012 = p01 + u * (p12 - p01);
  const Row p123 = p12 + u * (p23 - p12);
  const Row mid = p012 + u * (p123 - p012);
  BezierControls<Derived> left(4, B.cols()), right(4, B.cols());
  left << B.row(0), p01, p012, mid;
  right << mid, p123, p23, B.row(3);
  return {left, right};
}

/// Bézier controls of the Hermite segment from p0 (tangent m0) to p1 (tangent m1) lasting h.
template <class Derived>
BezierControls<Derived> hermite_to_bezier(const Eigen::MatrixBase<Derived>& p0, const Eigen::MatrixBase<Derived>& m0,
                                          const Eigen::MatrixBase<Derived>& p1, const Eigen::MatrixBase<Derived>& m1,
                                          typename Derived::Scalar h) {
  using S = typename Derived::Scalar;
  BezierControls<Derived> B(4, p0.size());
  B.row(0) = p0;
  B.row(1) = p0 + (h / S(3)) * m0;
  B.row(2) = p1 - (h / S(3)) * m1;
  B.row(3) = p1;
  return B;
}

/// Hermite form of a Bézier segment lasting h, as rows [p0; m0; p1; m1] (time tangents).
template <class Derived>
BezierControls<Derived> bezier_to_hermite(const Eigen::MatrixBase<Derived>& B, typename Derived::Scalar h) {
  using S = typename Derived::Scalar;
  BezierControls<Derived> H(4, B.cols());
  H.row(0) = B.row(0);
  H.row(1) = (S(3) / h) * (B.row(1) - B.row(0));
  H.row(2) = B.row(3);
  H.row(3) = (S(3) / h) * (B.row(3) - B.row(2));
  return H;
}

}  // namespace animkit::curves
