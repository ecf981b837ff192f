#pragma once
// Piecewise cubic Hermite curves over non-uniform knots: values plus incoming/outgoing tangents
// per knot. This is the common evaluator for natural/clamped splines, Catmull-Rom, cardinal and
// Kochanek-Bartels curves and glTF CUBICSPLINE samplers.
//
// Segment i spans [t_i, t_{i+1}], h = t_{i+1} - t_i, s = (t - t_i) / h:
//   p(t) = h00(s) p_i + h h10(s) out_i + h01(s) p_{i+1} + h h11(s) in_{i+1}
// Tangents are derivatives with respect to time t (not s), as in glTF.
#include <Eigen/Core>
#include <array>
#include <span>

#include "animkit/curves/knots.h"

namespace animkit::curves {

/// Cubic Hermite basis (h00, h10, h01, h11) at s in [0, 1], or its Order-th derivative in s
/// (Order 0, 1 or 2).
template <int Order, class S>
std::array<S, 4> hermite_basis(S s) {
  static_assert(Order >= 0 && Order <= 2, "Hermite basis derivatives of order 0, 1, 2");
  const S s2 = s * s, s3 = s2 * s;
  if constexpr (Order == 0)
    return {S(2) * s3 - S(3) * s2 + S(1), s3 - S(2) * s2 + s, S(3) * s2 - S(2) * s3, s3 - s2};
  else if constexpr (Order == 1)
    return {S(6) * (s2 - s), S(3) * s2 - S(4) * s + S(1), S(6) * (s - s2), S(3) * s2 - S(2) * s};
  else
    return {S(12) * s - S(6), S(6) * s - S(4), S(6) - S(12) * s, S(6) * s - S(2)};
}

/// Runtime-order form of hermite_basis (order 0, 1 or 2).
template <class S>
std::array<S, 4> hermite_basis(S s, int order) {
  return order == 0 ? hermite_basis<0>(s) : order == 1 ? hermite_basis<1>(s) : hermite_basis<2>(s);
}

/// A piecewise cubic Hermite curve with one row per knot (n×dim values and tangents).
/// At an interior knot the right-hand segment is used, so derivative(t_i) sees out_i. Outside
/// [t_0, t_{n-1}] the curve follows its Extrapolation (default Clamp). A single knot is a
/// constant curve.
class HermiteSpline {
 public:
  HermiteSpline() = default;
  /// C1 curve: the same tangent on both sides of each knot.
  HermiteSpline(Eigen::VectorXd times, Eigen::MatrixXd values, Eigen::MatrixXd tangents,
                Extrapolation extrapolation = Extrapolation::Clamp);
  /// Separate incoming (end of the segment before the knot) and outgoing tangents per knot.
  HermiteSpline(Eigen::VectorXd times, Eigen::MatrixXd values, Eigen::MatrixXd in_tangents,
                Eigen::MatrixXd out_tangents, Extrapolation extrapolation = Extrapolation::Clamp);

  Eigen::Index size() const { return times_.size(); }
  Eigen::Index dim() const { return values_.cols(); }
  const Eigen::VectorXd& times() const { return times_; }
  const Eigen::MatrixXd& values() const { return values_; }
  const Eigen::MatrixXd& out_tangents() const { return out_; }
  /// Same matrix as out_tangents() when the curve was built with one tangent per knot.
  const Eigen::MatrixXd& in_tangents() const { return in_.size() ? in_ : out_; }
  Extrapolation extrapolation() const { return extrapolation_; }
  void set_extrapolation(Extrapolation e) { extrapolation_ = e; }

  /// Value (order 0), first (1) or second (2) time derivative at t, as a 1×dim row.
  Eigen::RowVectorXd evaluate(double t, int order = 0) const;
  Eigen::RowVectorXd value(double t) const { return evaluate(t, 0); }
  Eigen::RowVectorXd derivative(double t) const { return evaluate(t, 1); }
  Eigen::RowVectorXd second_derivative(double t) const { return evaluate(t, 2); }
  /// Batched: out (resized to t.size()×dim) row k = evaluate(t[k], order). Sorted t walks a
  /// forward cursor (O(1) per sample); unsorted t falls back to binary search per sample.
  void evaluate(std::span<const double> t, Eigen::MatrixXd& out, int order = 0) const;

 private:
  template <int Order>
  void eval_into(double t, Eigen::Index& hint, double* out, Eigen::Index stride) const;
  template <int Order>
  void eval_many(std::span<const double> t, Eigen::MatrixXd& out) const;

  Eigen::VectorXd times_;
  Eigen::MatrixXd values_, out_, in_;  // in_ is empty when in == out
  Extrapolation extrapolation_ = Extrapolation::Clamp;
};

}  // namespace animkit::curves
