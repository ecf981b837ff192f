#pragma once
// Step (glTF STEP) and piecewise linear (glTF LINEAR, for vectors) curves over non-uniform
// knots, one row of values per knot. A single knot is a constant curve.
#include <Eigen/Core>
#include <span>

#include "animkit/curves/knots.h"

namespace animkit::curves {

/// Holds values.row(i) on [t_i, t_{i+1}); the last value from t_{n-1} on, the first before t_0.
/// All derivatives are zero (the jumps are not differentiated).
class StepCurve {
 public:
  StepCurve() = default;
  StepCurve(Eigen::VectorXd times, Eigen::MatrixXd values);

  Eigen::Index size() const { return times_.size(); }
  Eigen::Index dim() const { return values_.cols(); }
  const Eigen::VectorXd& times() const { return times_; }
  const Eigen::MatrixXd& values() const { return values_; }

  /// Value (order 0) or derivative (1, 2: zero) at t as a 1×dim row.
  Eigen::RowVectorXd evaluate(double t, int order = 0) const;
  Eigen::RowVectorXd value(double t) const { return evaluate(t, 0); }
  /// Batched; sorted t uses a forward cursor, unsorted binary search.
  void evaluate(std::span<const double> t, Eigen::MatrixXd& out, int order = 0) const;

 private:
  Eigen::Index key_at(double t, Eigen::Index& hint) const;
  Eigen::VectorXd times_;
  Eigen::MatrixXd values_;
};

/// Straight segments between keys. Outside the range: Clamp holds the end value, Linear extends
/// the first/last segment. The derivative at an interior knot is that of the segment to its right.
class LinearCurve {
 public:
  LinearCurve() = default;
  LinearCurve(Eigen::VectorXd times, Eigen::MatrixXd values, Extrapolation extrapolation = Extrapolation::Clamp);

  Eigen::Index size() const { return times_.size(); }
  Eigen::Index dim() const { return values_.cols(); }
  const Eigen::VectorXd& times() const { return times_; }
  const Eigen::MatrixXd& values() const { return values_; }
  Extrapolation extrapolation() const { return extrapolation_; }

  /// Value (order 0), first (1) or second (2, always zero) derivative at t as a 1×dim row.
  Eigen::RowVectorXd evaluate(double t, int order = 0) const;
  Eigen::RowVectorXd value(double t) const { return evaluate(t, 0); }
  Eigen::RowVectorXd derivative(double t) const { return evaluate(t, 1); }
  /// Batched; sorted t uses a forward cursor, unsorted binary search.
  void evaluate(std::span<const double> t, Eigen::MatrixXd& out, int order = 0) const;

 private:
  void eval_into(double t, int order, Eigen::Index& hint, double* out, Eigen::Index stride) const;
  Eigen::VectorXd times_;
  Eigen::MatrixXd values_;
  Extrapolation extrapolation_ = Extrapolation::Clamp;
};

}  // namespace animkit::curves
