#include "animkit/curves/hermite_spline.h"

#include <stdexcept>
#include <utility>

namespace animkit::curves {

namespace {
void check_order(int order) {
  if (order < 0 || order > 2) detail::fail("order", "derivative order must be 0, 1 or 2, got " + std::to_string(order));
}
}  // namespace

HermiteSpline::HermiteSpline(Eigen::VectorXd times, Eigen::MatrixXd values, Eigen::MatrixXd tangents,
                             Extrapolation extrapolation)
    : times_(std::move(times)), values_(std::move(values)), out_(std::move(tangents)), extrapolation_(extrapolation) {
  validate_knots({times_.data(), static_cast<std::size_t>(times_.size())}, 1, "a Hermite spline");
  validate_values(values_, times_.size(), "values");
  validate_values(out_, times_.size(), "tangents");
  if (out_.cols() != values_.cols())
    detail::fail("tangents",
                 std::to_string(out_.cols()) + " columns for values of dimension " + std::to_string(values_.cols()));
}

HermiteSpline::HermiteSpline(Eigen::VectorXd times, Eigen::MatrixXd values, Eigen::MatrixXd in_tangents,
                             Eigen::MatrixXd out_tangents, Extrapolation extrapolation)
    : HermiteSpline(std::move(times), std::move(values), std::move(out_tangents), extrapolation) {
  validate_values(in_tangents, times_.size(), "in_tangents");
  if (in_tangents.cols() != values_.cols())
    detail::fail("in_tangents", std::to_string(in_tangents.cols()) + " columns for values of dimension " +
                                    std::to_string(values_.cols()));
  in_ = std::move(in_tangents);
}

// Writes dim entries at out[0], out[stride], ... so rows of a column-major matrix can be filled.
template <int Order>
inline void HermiteSpline::eval_into(double t, Eigen::Index& hint, double* out, Eigen::Index stride) const {
  constexpr int order = Order;
  detail::check_time(t);
  const Eigen::Index n = times_.size(), dim = values_.cols();
  const double* p = values_.data();
  const double* mo = out_.data();
  const double* mi = in_.size() ? in_.data() : out_.data();
  const double t0 = times_[0], tn = times_[n - 1];
  // Outside the range (and the single-knot case): end value, or the end tangent line.
  if (n == 1 || t < t0 || t > tn) {
    const bool front = n == 1 || t < t0;
    const Eigen::Index k = front ? 0 : n - 1;
    const double* m = front ? mo : mi;
    const double dt = t - (front ? t0 : tn);
    const bool lin = extrapolation_ == Extrapolation::Linear;
    for (Eigen::Index d = 0; d < dim; ++d) {
      const double pk = p[k + d * n], mk = m[k + d * n];
      out[d * stride] = order == 0 ? (lin ? pk + mk * dt : pk) : (order == 1 && lin ? mk : 0.0);
    }
    return;
  }
  hint = find_segment({times_.data(), static_cast<std::size_t>(n)}, t, hint);
  const Eigen::Index i = hint;
  const double h = times_[i + 1] - times_[i];
  const double s = (t - times_[i]) / h;
  const auto b = hermite_basis<Order>(s);
  // d/dt = (1/h) d/ds: values pick up 1/h^order, tangents (already scaled by h) 1/h^(order-1).
  const double inv_h = 1.0 / h;
  const double wp = order == 0 ? 1.0 : order == 1 ? inv_h : inv_h * inv_h;
  const double wm = order == 0 ? h : order == 1 ? 1.0 : inv_h;
  const double c0 = wp * b[0], c1 = wm * b[1], c2 = wp * b[2], c3 = wm * b[3];
  for (Eigen::Index d = 0; d < dim; ++d) {
    const Eigen::Index o = d * n + i;
    out[d * stride] = c0 * p[o] + c1 * mo[o] + c2 * p[o + 1] + c3 * mi[o + 1];
  }
}

template <int Order>
void HermiteSpline::eval_many(std::span<const double> t, Eigen::MatrixXd& out) const {
  const auto m = static_cast<Eigen::Index>(t.size());
  out.resize(m, values_.cols());
  Eigen::Index hint = 0;
  for (Eigen::Index k = 0; k < m; ++k) eval_into<Order>(t[k], hint, out.data() + k, m);
}

Eigen::RowVectorXd HermiteSpline::evaluate(double t, int order) const {
  check_order(order);
  if (times_.size() == 0) throw std::logic_error("HermiteSpline::evaluate on an empty curve");
  Eigen::RowVectorXd r(values_.cols());
  Eigen::Index hint = -1;
  if (order == 0) eval_into<0>(t, hint, r.data(), 1);
  if (order == 1) eval_into<1>(t, hint, r.data(), 1);
  if (order == 2) eval_into<2>(t, hint, r.data(), 1);
  return r;
}

void HermiteSpline::evaluate(std::span<const double> t, Eigen::MatrixXd& out, int order) const {
  check_order(order);
  if (times_.size() == 0) throw std::logic_error("HermiteSpline::evaluate on an empty curve");
  // One loop per order so the basis is inlined and the order branch leaves the sample loop.
  if (order == 0) eval_many<0>(t, out);
  if (order == 1) eval_many<1>(t, out);
  if (order == 2) eval_many<2>(t, out);
}

}  // namespace animkit::curves
