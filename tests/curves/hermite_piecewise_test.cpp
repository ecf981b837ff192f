#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "animkit/curves/hermite_spline.h"
#include "animkit/curves/piecewise.h"
#include "test_util.h"

namespace animkit::curves {
namespace {

TEST(Hermite, InterpolatesEndpointsAndTangents) {
  Eigen::VectorXd t(3);
  t << 0, 0.5, 2;
  Eigen::MatrixXd p(3, 2), m(3, 2);
  p << 0, 1, 2, -1, 1, 3;
  m << 1, 0, -2, 4, 0.5, 0.5;
  const HermiteSpline s(t, p, m);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((s.value(t[i]) - p.row(i)).norm(), 1e-14);
    EXPECT_LT((s.derivative(t[i]) - m.row(i)).norm(), 1e-13);
  }
  // Left limit of the derivative at the middle knot is the same tangent (C1).
  EXPECT_LT((s.derivative(0.5 - 1e-9) - m.row(1)).norm(), 1e-6);
}

TEST(Hermite, SeparateInAndOutTangents) {
  Eigen::VectorXd t(3);
  t << 0, 1, 3;
  Eigen::MatrixXd p(3, 1), in(3, 1), out(3, 1);
  p << 0, 1, 0;
  in << 9, 2, -1;   // in[0] is never used inside the range
  out << 1, -3, 7;  // out[2] is never used inside the range
  const HermiteSpline s(t, p, in, out);
  EXPECT_NEAR(s.derivative(0)[0], 1, 1e-13);
  EXPECT_NEAR(s.derivative(1 - 1e-9)[0], 2, 1e-6);  // end of segment 0: in_1
  EXPECT_NEAR(s.derivative(1)[0], -3, 1e-13);       // start of segment 1: out_1
  EXPECT_NEAR(s.derivative(3)[0], -1, 1e-13);       // last knot: in_2
  EXPECT_EQ(s.in_tangents()(1, 0), 2);
  EXPECT_EQ(s.out_tangents()(1, 0), -3);
}

TEST(Hermite, MatchesGltfCubicSplineFormula) {
  // glTF 2.0 CUBICSPLINE: p = (2s³-3s²+1)v0 + td(s³-2s²+s)b0 + (-2s³+3s²)v1 + td(s³-s²)a1.
  Eigen::VectorXd t(2);
  t << 1, 2.5;
  Eigen::MatrixXd v(2, 1), a(2, 1), b(2, 1);
  v << 2, -1;
  a << 0, 0.7;  // in-tangents
  b << -4, 0;   // out-tangents
  const HermiteSpline s(t, v, a, b);
  const double td = 1.5;
  for (double x = 1; x <= 2.5; x += 0.1) {
    const double u = (x - 1) / td;
    const double ref = (2 * u * u * u - 3 * u * u + 1) * 2 + td * (u * u * u - 2 * u * u + u) * -4 +
                       (-2 * u * u * u + 3 * u * u) * -1 + td * (u * u * u - u * u) * 0.7;
    EXPECT_NEAR(s.value(x)[0], ref, 1e-13);
  }
}

TEST(Hermite, SingleKeyIsConstant) {
  Eigen::VectorXd t(1);
  t << 2;
  Eigen::MatrixXd p(1, 2), m(1, 2);
  p << 3, 4;
  m << 1, 1;
  const HermiteSpline s(t, p, m);
  EXPECT_EQ(s.value(-1), p.row(0));
  EXPECT_EQ(s.value(2), p.row(0));
  EXPECT_EQ(s.derivative(5)[0], 0.0);
}

TEST(Hermite, BadInputThrows) {
  Eigen::VectorXd t(2);
  t << 0, 1;
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(2, 2), m3 = Eigen::MatrixXd::Zero(2, 3), mr = Eigen::MatrixXd::Zero(3, 2);
  test::expect_input_error([&] { HermiteSpline(t, p, m3); }, {"tangents", "3 columns"});
  test::expect_input_error([&] { HermiteSpline(t, p, mr); }, {"tangents", "3 rows for 2 knots"});
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(2, 2);
  bad(0, 1) = std::numeric_limits<double>::infinity();
  test::expect_input_error([&] { HermiteSpline(t, p, bad, p); }, {"in_tangents", "row 0", "not finite"});
  Eigen::VectorXd empty(0);
  test::expect_input_error([&] { HermiteSpline(empty, Eigen::MatrixXd(0, 1), Eigen::MatrixXd(0, 1)); },
                           {"at least 1", "got 0"});
}

TEST(Step, HoldsValueUntilNextKey) {
  Eigen::VectorXd t(3);
  t << 0, 1, 2;
  Eigen::MatrixXd v(3, 1);
  v << 5, 6, 7;
  const StepCurve s(t, v);
  EXPECT_EQ(s.value(-1)[0], 5);
  EXPECT_EQ(s.value(0)[0], 5);
  EXPECT_EQ(s.value(0.999)[0], 5);
  EXPECT_EQ(s.value(1)[0], 6);
  EXPECT_EQ(s.value(1.5)[0], 6);
  EXPECT_EQ(s.value(2)[0], 7);
  EXPECT_EQ(s.value(9)[0], 7);
  EXPECT_EQ(s.evaluate(1.5, 1)[0], 0);
  const std::vector<double> xs{2, -1, 1.5, 0.2, 1};
  Eigen::MatrixXd out;
  s.evaluate(xs, out);
  EXPECT_EQ(out(0, 0), 7);
  EXPECT_EQ(out(1, 0), 5);
  EXPECT_EQ(out(2, 0), 6);
  EXPECT_EQ(out(3, 0), 5);
  EXPECT_EQ(out(4, 0), 6);
}

TEST(Linear, InterpolatesAndExtrapolates) {
  Eigen::VectorXd t(3);
  t << 0, 2, 3;
  Eigen::MatrixXd v(3, 2);
  v << 0, 1, 4, 1, 1, 0;
  LinearCurve c(t, v);
  EXPECT_NEAR(c.value(1)[0], 2, 1e-15);
  EXPECT_NEAR(c.value(2.5)[0], 2.5, 1e-15);
  EXPECT_NEAR(c.value(2.5)[1], 0.5, 1e-15);
  EXPECT_NEAR(c.derivative(2.5)[0], -3, 1e-15);
  EXPECT_EQ(c.value(-1)[0], 0);
  EXPECT_EQ(c.value(4)[0], 1);
  EXPECT_EQ(c.derivative(4)[0], 0);
  const LinearCurve e(t, v, Extrapolation::Linear);
  EXPECT_NEAR(e.value(-1)[0], -2, 1e-15);
  EXPECT_NEAR(e.value(4)[0], -2, 1e-15);
  EXPECT_NEAR(e.derivative(4)[0], -3, 1e-15);
  std::vector<double> xs;
  for (double x = -1; x < 4; x += 0.01) xs.push_back(x);
  Eigen::MatrixXd out;
  e.evaluate(xs, out);
  for (std::size_t k = 0; k < xs.size(); ++k) ASSERT_EQ(out.row(k), e.value(xs[k]));
}

TEST(Linear, BadInputThrows) {
  Eigen::VectorXd t(2);
  t << 1, 1;
  test::expect_input_error([&] { LinearCurve(t, Eigen::MatrixXd::Zero(2, 1)); }, {"knot 1", "strictly increasing"});
  t << 0, 1;
  test::expect_input_error([&] { StepCurve(t, Eigen::MatrixXd::Zero(2, 0)); }, {"values", "no columns"});
}

}  // namespace
}  // namespace animkit::curves
