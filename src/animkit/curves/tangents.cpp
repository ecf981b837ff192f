#include "animkit/curves/tangents.h"

#include <cmath>

namespace animkit::curves {

namespace {

void check_inputs(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, const char* what) {
  validate_knots({times.data(), static_cast<std::size_t>(times.size())}, 2, what);
  validate_values(values, times.size(), "values");
}

void check_param(double v, const char* name, std::size_t key) {
  if (!std::isfinite(v)) detail::fail("key " + std::to_string(key), std::string(name) + " is not finite");
}

// The general rule; catmull_rom/cardinal are the C = B = 0 case. `param(i)` gives key i's KbParams.
template <class Params>
TangentPair kb(const Eigen::VectorXd& t, const Eigen::MatrixXd& p, Params param) {
  const Eigen::Index n = t.size();
  TangentPair r{Eigen::MatrixXd(n, p.cols()), Eigen::MatrixXd(n, p.cols())};
  auto chord = [&](Eigen::Index i) -> Eigen::RowVectorXd { return (p.row(i + 1) - p.row(i)) / (t[i + 1] - t[i]); };
  const KbParams& f = param(0);
  r.in.row(0) = r.out.row(0) = (1 - f.tension) * chord(0);
  const KbParams& l = param(n - 1);
  r.in.row(n - 1) = r.out.row(n - 1) = (1 - l.tension) * chord(n - 2);
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    const KbParams& k = param(i);
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    const double a = h1 / (h0 + h1), s = 1 - k.tension;
    const Eigen::RowVectorXd d0 = chord(i - 1), d1 = chord(i);
    const double c = k.continuity, b = k.bias;
    r.out.row(i) = s * ((1 + c) * (1 + b) * a * d0 + (1 - c) * (1 - b) * (1 - a) * d1);
    r.in.row(i) = s * ((1 - c) * (1 + b) * a * d0 + (1 + c) * (1 - b) * (1 - a) * d1);
  }
  return r;
}

}  // namespace

Eigen::MatrixXd catmull_rom_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values) {
  return cardinal_tangents(times, values, 0.0);
}

Eigen::MatrixXd cardinal_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, double tension) {
  check_inputs(times, values, "cardinal tangents");
  check_param(tension, "tension", 0);
  const KbParams k{tension, 0, 0};
  return kb(times, values, [&](Eigen::Index) -> const KbParams& { return k; }).out;
}

TangentPair kochanek_bartels_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const KbParams& params) {
  return kochanek_bartels_tangents(times, values, std::vector<KbParams>(times.size(), params));
}

TangentPair kochanek_bartels_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const std::vector<KbParams>& params) {
  check_inputs(times, values, "Kochanek-Bartels tangents");
  if (params.size() != static_cast<std::size_t>(times.size()))
    detail::fail("params", std::to_string(params.size()) + " parameter sets for " + std::to_string(times.size()) +
                               " knots (need one per knot)");
  for (std::size_t i = 0; i < params.size(); ++i) {
    check_param(params[i].tension, "tension", i);
    check_param(params[i].continuity, "continuity", i);
    check_param(params[i].bias, "bias", i);
  }
  return kb(times, values, [&](Eigen::Index i) -> const KbParams& { return params[static_cast<std::size_t>(i)]; });
}

HermiteSpline catmull_rom_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                 Extrapolation extrapolation) {
  return HermiteSpline(times, values, catmull_rom_tangents(times, values), extrapolation);
}

HermiteSpline kochanek_bartels_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const KbParams& params, Extrapolation extrapolation) {
  TangentPair tp = kochanek_bartels_tangents(times, values, params);
  return HermiteSpline(times, values, std::move(tp.in), std::move(tp.out), extrapolation);
}

}  // namespace animkit::curves
