#include "animkit/curves/piecewise.h"

#include <stdexcept>
#include <utility>

namespace animkit::curves {

namespace {
void check_order(int order) {
  if (order < 0 || order > 2) detail::fail("order", "derivative order must be 0, 1 or 2, got " + std::to_string(order));
}
std::span<const double> as_span(const Eigen::VectorXd& v) { return {v.data(), static_cast<std::size_t>(v.size())}; }
}  // namespace

// ---------------------------------------------------------------------------------- StepCurve

StepCurve::StepCurve(Eigen::VectorXd times, Eigen::MatrixXd values)
    : times_(std::move(times)), values_(std::move(values)) {
  validate_knots(as_span(times_), 1, "a step curve");
  validate_values(values_, times_.size(), "values");
}

Eigen::Index StepCurve::key_at(double t, Eigen::Index& hint) const {
  detail::check_time(t);
  const Eigen::Index n = times_.size();
  if (n == 1) return 0;
  hint = find_segment(as_span(times_), t, hint);
  return t >= times_[hint + 1] ? hint + 1 : hint;  // only the last segment reaches its end knot
}

Eigen::RowVectorXd StepCurve::evaluate(double t, int order) const {
  check_order(order);
  if (times_.size() == 0) throw std::logic_error("StepCurve::evaluate on an empty curve");
  Eigen::Index hint = -1;
  const Eigen::Index k = key_at(t, hint);
  if (order > 0) return Eigen::RowVectorXd::Zero(values_.cols());
  return values_.row(k);
}

void StepCurve::evaluate(std::span<const double> t, Eigen::MatrixXd& out, int order) const {
  check_order(order);
  if (times_.size() == 0) throw std::logic_error("StepCurve::evaluate on an empty curve");
  const auto m = static_cast<Eigen::Index>(t.size());
  out.resize(m, values_.cols());
  Eigen::Index hint = 0;
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index key = key_at(t[k], hint);
    if (order == 0)
      out.row(k) = values_.row(key);
    else
      out.row(k).setZero();
  }
}

// -------------------------------------------------------------------------------- LinearCurve

LinearCurve::LinearCurve(Eigen::VectorXd times, Eigen::MatrixXd values, Extrapolation extrapolation)
    : times_(std::move(times)), values_(std::move(values)), extrapolation_(extrapolation) {
  validate_knots(as_span(times_), 1, "a linear curve");
  validate_values(values_, times_.size(), "values");
}

void LinearCurve::eval_into(double t, int order, Eigen::Index& hint, double* out, Eigen::Index stride) const {
  detail::check_time(t);
  const Eigen::Index n = times_.size(), dim = values_.cols();
  const double* p = values_.data();
  if (n == 1 || order == 2 || (extrapolation_ == Extrapolation::Clamp && (t < times_[0] || t > times_[n - 1]))) {
    // Constant pieces: a single key, the clamped outside, or any second derivative.
    const Eigen::Index k = t < times_[0] ? 0 : n - 1;
    for (Eigen::Index d = 0; d < dim; ++d) out[d * stride] = order == 0 ? p[k + d * n] : 0.0;
    return;
  }
  // Inside, or linear extrapolation: segment search clamps to the end segments, whose line
  // then continues past the ends.
  hint = find_segment(as_span(times_), t, hint);
  const Eigen::Index i = hint;
  const double h = times_[i + 1] - times_[i];
  const double s = (t - times_[i]) / h;
  for (Eigen::Index d = 0; d < dim; ++d) {
    const double p0 = p[i + d * n], p1 = p[i + 1 + d * n];
    out[d * stride] = order == 0 ? p0 + s * (p1 - p0) : (p1 - p0) / h;
  }
}

Eigen::RowVectorXd LinearCurve::evaluate(double t, int order) const {
  check_order(order);
  if (times_.size() == 0) throw std::logic_error("LinearCurve::evaluate on an empty curve");
  Eigen::RowVectorXd r(values_.cols());
  Eigen::Index hint = -1;
  eval_into(t, order, hint, r.data(), 1);
  return r;
}

void LinearCurve::evaluate(std::span<const double> t, Eigen::MatrixXd& out, int order) const {
  check_order(order);
  if (times_.size() == 0) throw std::logic_error("LinearCurve::evaluate on an empty curve");
  const auto m = static_cast<Eigen::Index>(t.size());
  out.resize(m, values_.cols());
  Eigen::Index hint = 0;
  for (Eigen::Index k = 0; k < m; ++k) eval_into(t[k], order, hint, out.data() + k, m);
}

}  // namespace animkit::curves
