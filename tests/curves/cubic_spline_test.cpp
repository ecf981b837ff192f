#include "animkit/curves/cubic_spline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "animkit/curves/tridiagonal.h"
#include "test_util.h"

namespace animkit::curves {
namespace {

using test::random_knots;

TEST(NaturalSpline, ReproducesStraightLineExactly) {
  std::mt19937 rng(1);
  const Eigen::VectorXd t = random_knots(9, rng);
  Eigen::MatrixXd y(9, 2);
  y.col(0) = 3.0 * t.array() - 2.0;
  y.col(1) = -0.5 * t.array() + 7.0;
  const HermiteSpline s = natural_cubic_spline(t, y);
  for (double x = t[0]; x <= t[8]; x += 0.013) {
    EXPECT_NEAR(s.value(x)[0], 3.0 * x - 2.0, 1e-12);
    EXPECT_NEAR(s.value(x)[1], -0.5 * x + 7.0, 1e-12);
    EXPECT_NEAR(s.derivative(x)[0], 3.0, 1e-11);
    EXPECT_NEAR(s.second_derivative(x)[0], 0.0, 1e-9);
  }
}

TEST(NaturalSpline, InterpolatesZeroEndCurvatureAndC2) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-2, 2);
  const int n = 12;
  const Eigen::VectorXd t = random_knots(n, rng, 0.05, 2.0);
  Eigen::MatrixXd y(n, 1);
  for (int i = 0; i < n; ++i) y(i, 0) = u(rng);
  const HermiteSpline s = natural_cubic_spline(t, y);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(s.value(t[i])[0], y(i, 0), 1e-12);
  EXPECT_NEAR(s.second_derivative(t[0])[0], 0.0, 1e-9);
  EXPECT_NEAR(s.second_derivative(t[n - 1])[0], 0.0, 1e-9);
  const double eps = 1e-7;
  for (int i = 1; i + 1 < n; ++i) {
    // Left and right limits of value, slope and curvature at the interior knot.
    const double xl = t[i] - eps, xr = t[i] + eps;
    EXPECT_NEAR(s.value(xl)[0], s.value(xr)[0], 1e-5);
    EXPECT_NEAR(s.derivative(xl)[0], s.derivative(xr)[0], 1e-4);
    EXPECT_NEAR(s.second_derivative(xl)[0], s.second_derivative(xr)[0],
                1e-3 * (1 + std::abs(s.second_derivative(xr)[0])));
  }
}

TEST(NaturalSpline, SlopesSolveTheDenseSystem) {
  // Build the C2 system densely and solve with Eigen; the O(n) builder must agree.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 30;
  const Eigen::VectorXd t = random_knots(n, rng, 0.01, 3.0);
  Eigen::MatrixXd y(n, 2);
  for (int i = 0; i < n; ++i) y(i, 0) = u(rng), y(i, 1) = u(rng);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), rhs(n, 2);
  for (int i = 0; i < n; ++i) {
    const double rl = i > 0 ? 1.0 / (t[i] - t[i - 1]) : 0.0, rr = i + 1 < n ? 1.0 / (t[i + 1] - t[i]) : 0.0;
    A(i, i) = 2 * (rl + rr);
    if (i > 0) A(i, i - 1) = rl;
    if (i + 1 < n) A(i, i + 1) = rr;
    for (int k = 0; k < 2; ++k)
      rhs(i, k) = 3 * ((i > 0 ? rl * rl * (y(i, k) - y(i - 1, k)) : 0.0) +
                       (i + 1 < n ? rr * rr * (y(i + 1, k) - y(i, k)) : 0.0));
  }
  const Eigen::MatrixXd ref = A.partialPivLu().solve(rhs);
  const Eigen::MatrixXd m = natural_spline_slopes(t, y);
  EXPECT_LT((m - ref).cwiseAbs().maxCoeff(), 1e-9 * ref.cwiseAbs().maxCoeff());
  // And the generic Thomas solver on the same tridiagonal.
  Eigen::VectorXd a(n), b(n), c(n);
  for (int i = 0; i < n; ++i) {
    a[i] = i > 0 ? A(i, i - 1) : 0.0;
    b[i] = A(i, i);
    c[i] = i + 1 < n ? A(i, i + 1) : 0.0;
  }
  EXPECT_LT((solve_tridiagonal<double>(a, b, c, rhs) - ref).cwiseAbs().maxCoeff(), 1e-9 * ref.cwiseAbs().maxCoeff());
}

TEST(NaturalSpline, ScalarFastPathMatchesGenericSolverOnManyKnots) {
  // 20k knots with spacings over six orders of magnitude exercise the minor rescaling.
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1), e(-6, 0);
  const int n = 20000;
  Eigen::VectorXd t(n);
  t[0] = 0;
  for (int i = 1; i < n; ++i) t[i] = t[i - 1] + std::pow(10.0, e(rng));
  Eigen::MatrixXd y(n, 1);
  for (int i = 0; i < n; ++i) y(i, 0) = u(rng);
  Eigen::VectorXd a(n), b(n), c(n);
  Eigen::MatrixXd rhs(n, 1);
  for (int i = 0; i < n; ++i) {
    const double rl = i > 0 ? 1.0 / (t[i] - t[i - 1]) : 0.0, rr = i + 1 < n ? 1.0 / (t[i + 1] - t[i]) : 0.0;
    a[i] = rl, b[i] = 2 * (rl + rr), c[i] = rr;
    rhs(i, 0) =
        3 * ((i > 0 ? rl * rl * (y(i, 0) - y(i - 1, 0)) : 0.0) + (i + 1 < n ? rr * rr * (y(i + 1, 0) - y(i, 0)) : 0.0));
  }
  const Eigen::MatrixXd ref = solve_tridiagonal<double>(a, b, c, rhs);
  Eigen::MatrixXd m;
  SplineWorkspace ws;
  natural_spline_slopes(t, y, m, ws);
  EXPECT_LT(((m - ref).array().abs() / (1.0 + ref.array().abs())).maxCoeff(), 1e-10);
  // Reusing the buffers gives the same answer.
  Eigen::MatrixXd again;
  natural_spline_slopes(t, y, again, ws);
  EXPECT_EQ(again, m);
}

TEST(ClampedSpline, MatchesDenseSystemWithBothEndsFixed) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 15;
  const Eigen::VectorXd t = random_knots(n, rng, 0.01, 2.0);
  Eigen::MatrixXd y(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) y(i, k) = u(rng);
  Eigen::RowVectorXd s0(3), s1(3);
  s0 << 1, -2, 0.5;
  s1 << 0, 3, -1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), rhs(n, 3);
  A(0, 0) = A(n - 1, n - 1) = 1;
  rhs.row(0) = s0;
  rhs.row(n - 1) = s1;
  for (int i = 1; i + 1 < n; ++i) {
    const double rl = 1.0 / (t[i] - t[i - 1]), rr = 1.0 / (t[i + 1] - t[i]);
    A(i, i - 1) = rl, A(i, i) = 2 * (rl + rr), A(i, i + 1) = rr;
    rhs.row(i) = 3 * (rl * rl * (y.row(i) - y.row(i - 1)) + rr * rr * (y.row(i + 1) - y.row(i)));
  }
  const Eigen::MatrixXd ref = A.partialPivLu().solve(rhs);
  EXPECT_LT((clamped_spline_slopes(t, y, s0, s1) - ref).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(NaturalSpline, TwoKnotsIsTheLine) {
  Eigen::VectorXd t(2);
  t << 1, 3;
  Eigen::MatrixXd y(2, 1);
  y << 5, 1;
  const HermiteSpline s = natural_cubic_spline(t, y);
  EXPECT_NEAR(s.value(2.0)[0], 3.0, 1e-14);
  EXPECT_NEAR(s.derivative(1.5)[0], -2.0, 1e-14);
}

TEST(ClampedSpline, ReproducesCubicPolynomialExactly) {
  auto f = [](double x) { return 0.5 * x * x * x - 2 * x * x + x - 3; };
  auto df = [](double x) { return 1.5 * x * x - 4 * x + 1; };
  auto d2f = [](double x) { return 3 * x - 4; };
  std::mt19937 rng(4);
  const int n = 10;
  const Eigen::VectorXd t = random_knots(n, rng);
  Eigen::MatrixXd y(n, 1);
  for (int i = 0; i < n; ++i) y(i, 0) = f(t[i]);
  Eigen::RowVectorXd s0(1), s1(1);
  s0 << df(t[0]);
  s1 << df(t[n - 1]);
  const HermiteSpline s = clamped_cubic_spline(t, y, s0, s1);
  for (double x = t[0]; x <= t[n - 1]; x += 0.0173) {
    EXPECT_NEAR(s.value(x)[0], f(x), 1e-10) << x;
    EXPECT_NEAR(s.derivative(x)[0], df(x), 1e-9) << x;
    EXPECT_NEAR(s.second_derivative(x)[0], d2f(x), 1e-8) << x;
  }
}

TEST(CubicSpline, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 8;
  const Eigen::VectorXd t = random_knots(n, rng);
  Eigen::MatrixXd y(n, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) y(i, k) = u(rng);
  const HermiteSpline s = natural_cubic_spline(t, y);
  const double h = 1e-6;
  for (double x = t[0] + 0.01; x < t[n - 1] - 0.01; x += 0.05) {
    const Eigen::RowVectorXd fd1 = (s.value(x + h) - s.value(x - h)) / (2 * h);
    const Eigen::RowVectorXd fd2 = (s.derivative(x + h) - s.derivative(x - h)) / (2 * h);
    EXPECT_LT((s.derivative(x) - fd1).cwiseAbs().maxCoeff(), 1e-6) << x;
    EXPECT_LT((s.second_derivative(x) - fd2).cwiseAbs().maxCoeff(), 1e-5) << x;
  }
}

TEST(CubicSpline, ExtrapolationClampAndLinear) {
  Eigen::VectorXd t(4);
  t << 0, 1, 2.5, 3;
  Eigen::MatrixXd y(4, 1);
  y << 0, 2, 1, 4;
  HermiteSpline s = natural_cubic_spline(t, y);
  EXPECT_EQ(s.value(-3)[0], 0.0);
  EXPECT_EQ(s.value(10)[0], 4.0);
  EXPECT_EQ(s.derivative(-3)[0], 0.0);
  EXPECT_EQ(s.second_derivative(10)[0], 0.0);
  s.set_extrapolation(Extrapolation::Linear);
  const double m0 = s.derivative(0)[0], m3 = s.derivative(3)[0];
  EXPECT_NEAR(s.value(-2)[0], -2 * m0, 1e-12);
  EXPECT_NEAR(s.value(5)[0], 4 + 2 * m3, 1e-12);
  EXPECT_NEAR(s.derivative(5)[0], m3, 1e-12);
  EXPECT_EQ(s.second_derivative(5)[0], 0.0);
}

TEST(CubicSpline, BatchedSortedAndUnsortedAgreeWithSingle) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 50;
  const Eigen::VectorXd t = random_knots(n, rng, 0.01, 1.0);
  Eigen::MatrixXd y(n, 2);
  for (int i = 0; i < n; ++i) y(i, 0) = u(rng), y(i, 1) = u(rng);
  const HermiteSpline s = natural_cubic_spline(t, y);
  std::uniform_real_distribution<double> ut(t[0] - 1, t[n - 1] + 1);
  std::vector<double> xs(3000);
  for (double& x : xs) x = ut(rng);
  xs.push_back(t[0]);
  xs.push_back(t[n - 1]);
  xs.push_back(t[7]);
  std::vector<double> sorted = xs;
  std::sort(sorted.begin(), sorted.end());
  for (int order = 0; order <= 2; ++order) {
    Eigen::MatrixXd a, b;
    s.evaluate(xs, a, order);
    s.evaluate(sorted, b, order);
    ASSERT_EQ(a.rows(), static_cast<Eigen::Index>(xs.size()));
    ASSERT_EQ(a.cols(), 2);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      EXPECT_EQ(a.row(k), s.evaluate(xs[k], order)) << k;
      EXPECT_EQ(b.row(k), s.evaluate(sorted[k], order)) << k;
    }
  }
}

TEST(CubicSpline, BadInputThrows) {
  Eigen::VectorXd t1(1);
  t1 << 0;
  Eigen::MatrixXd y1(1, 1);
  y1 << 1;
  test::expect_input_error([&] { natural_cubic_spline(t1, y1); }, {"natural cubic spline", "at least 2"});
  Eigen::VectorXd t(3);
  t << 0, 2, 1;
  Eigen::MatrixXd y = Eigen::MatrixXd::Ones(3, 1);
  test::expect_input_error([&] { natural_cubic_spline(t, y); }, {"knot 2", "strictly increasing"});
  t << 0, 1, 2;
  Eigen::MatrixXd y2 = Eigen::MatrixXd::Ones(2, 1);
  test::expect_input_error([&] { natural_cubic_spline(t, y2); }, {"values", "2 rows for 3 knots"});
  y(1, 0) = std::numeric_limits<double>::quiet_NaN();
  test::expect_input_error([&] { natural_cubic_spline(t, y); }, {"values", "row 1", "not finite"});
  y(1, 0) = 0;
  Eigen::RowVectorXd s2(2), s1(1);
  s2 << 0, 0;
  s1 << 0;
  test::expect_input_error([&] { clamped_cubic_spline(t, y, s2, s1); }, {"start_slope", "dimension 1"});
  const HermiteSpline s = natural_cubic_spline(t, y);
  test::expect_input_error([&] { s.value(std::numeric_limits<double>::quiet_NaN()); }, {"not finite"});
  test::expect_input_error([&] { s.evaluate(0.5, 3); }, {"order"});
  // Knots so close that 1/h overflows: an error, not NaN slopes.
  Eigen::VectorXd tiny(3);
  tiny << 0, 1e-320, 1;
  test::expect_input_error([&] { natural_cubic_spline(tiny, y); }, {"knots", "knot spacing"});
}

}  // namespace
}  // namespace animkit::curves
