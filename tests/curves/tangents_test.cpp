#include "animkit/curves/tangents.h"

#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

namespace animkit::curves {
namespace {

Eigen::MatrixXd random_values(int n, int dim, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd y(n, dim);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < dim; ++k) y(i, k) = u(rng);
  return y;
}

TEST(CatmullRom, InterpolatesKnotsOnNonUniformKnots) {
  std::mt19937 rng(11);
  const Eigen::VectorXd t = test::random_knots(9, rng);
  const Eigen::MatrixXd y = random_values(9, 3, rng);
  const HermiteSpline s = catmull_rom_spline(t, y);
  for (int i = 0; i < 9; ++i) EXPECT_LT((s.value(t[i]) - y.row(i)).norm(), 1e-13);
}

TEST(CatmullRom, UniformKnotsMatchClassicFormula) {
  // Classic uniform Catmull-Rom on the segment P1..P2, u in [0, 1]:
  // 0.5 [2P1 + (-P0+P2)u + (2P0-5P1+4P2-P3)u² + (-P0+3P1-3P2+P3)u³]. Spacing 0.5 s.
  std::mt19937 rng(12);
  const double h = 0.5;
  Eigen::VectorXd t(5);
  for (int i = 0; i < 5; ++i) t[i] = 3 + h * i;
  const Eigen::MatrixXd P = random_values(5, 2, rng);
  const HermiteSpline s = catmull_rom_spline(t, P);
  for (int seg = 1; seg <= 2; ++seg) {
    const auto p0 = P.row(seg - 1), p1 = P.row(seg), p2 = P.row(seg + 1), p3 = P.row(seg + 2);
    for (double u = 0; u <= 1; u += 0.125) {
      const Eigen::RowVectorXd ref = 0.5 * (2 * p1 + (p2 - p0) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
                                            (-p0 + 3 * p1 - 3 * p2 + p3) * u * u * u);
      EXPECT_LT((s.value(t[seg] + u * h) - ref).norm(), 1e-13) << seg << " " << u;
    }
  }
}

TEST(CatmullRom, NonUniformTangentIsParabolaSlope) {
  // Exact for quadratics: the tangent is f'(t_i) at interior knots.
  std::mt19937 rng(13);
  const Eigen::VectorXd t = test::random_knots(7, rng);
  Eigen::MatrixXd y(7, 1);
  for (int i = 0; i < 7; ++i) y(i, 0) = 2 * t[i] * t[i] - t[i] + 1;
  const Eigen::MatrixXd m = catmull_rom_tangents(t, y);
  for (int i = 1; i < 6; ++i) EXPECT_NEAR(m(i, 0), 4 * t[i] - 1, 1e-12);
  // End rule: the chord slope.
  EXPECT_NEAR(m(0, 0), (y(1, 0) - y(0, 0)) / (t[1] - t[0]), 1e-12);
  EXPECT_NEAR(m(6, 0), (y(6, 0) - y(5, 0)) / (t[6] - t[5]), 1e-12);
}

TEST(KochanekBartels, ZeroParamsEqualCatmullRom) {
  std::mt19937 rng(14);
  const Eigen::VectorXd t = test::random_knots(8, rng);
  const Eigen::MatrixXd y = random_values(8, 2, rng);
  const TangentPair kb = kochanek_bartels_tangents(t, y, KbParams{});
  const Eigen::MatrixXd cr = catmull_rom_tangents(t, y);
  EXPECT_LT((kb.in - cr).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((kb.out - cr).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(KochanekBartels, UniformKnotsMatchOriginalFormula) {
  std::mt19937 rng(15);
  Eigen::VectorXd t(4);
  t << 0, 1, 2, 3;
  const Eigen::MatrixXd P = random_values(4, 1, rng);
  const double T = 0.3, C = -0.4, B = 0.2;
  const TangentPair kb = kochanek_bartels_tangents(t, P, KbParams{T, C, B});
  for (int i = 1; i <= 2; ++i) {
    const double back = P(i, 0) - P(i - 1, 0), fwd = P(i + 1, 0) - P(i, 0);
    const double src = (1 - T) * (1 + C) * (1 + B) / 2 * back + (1 - T) * (1 - C) * (1 - B) / 2 * fwd;
    const double dst = (1 - T) * (1 - C) * (1 + B) / 2 * back + (1 - T) * (1 + C) * (1 - B) / 2 * fwd;
    EXPECT_NEAR(kb.out(i, 0), src, 1e-14);
    EXPECT_NEAR(kb.in(i, 0), dst, 1e-14);
  }
}

TEST(KochanekBartels, ContinuityBreaksC1ButStillInterpolates) {
  std::mt19937 rng(16);
  const Eigen::VectorXd t = test::random_knots(6, rng);
  const Eigen::MatrixXd y = random_values(6, 1, rng);
  const HermiteSpline s = kochanek_bartels_spline(t, y, KbParams{0, 0.8, 0});
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(s.value(t[i])[0], y(i, 0), 1e-13);
  const double left = s.derivative(t[2] - 1e-9)[0], right = s.derivative(t[2])[0];
  EXPECT_NEAR(left, s.in_tangents()(2, 0), 1e-6);
  EXPECT_NEAR(right, s.out_tangents()(2, 0), 1e-12);
  EXPECT_GT(std::abs(left - right), 1e-3);
  // Per-key parameters: only key 2 has continuity.
  std::vector<KbParams> per(6);
  per[2].continuity = 0.8;
  const TangentPair tp = kochanek_bartels_tangents(t, y, per);
  EXPECT_EQ(tp.in(2, 0), s.in_tangents()(2, 0));
  EXPECT_EQ(tp.in(3, 0), tp.out(3, 0));
}

TEST(Cardinal, TensionScalesAndOneGivesZero) {
  std::mt19937 rng(17);
  const Eigen::VectorXd t = test::random_knots(6, rng);
  const Eigen::MatrixXd y = random_values(6, 2, rng);
  EXPECT_EQ(cardinal_tangents(t, y, 1.0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((cardinal_tangents(t, y, 0.25) - 0.75 * catmull_rom_tangents(t, y)).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Tangents, BadInputThrows) {
  Eigen::VectorXd t(1);
  t << 0;
  test::expect_input_error([&] { catmull_rom_tangents(t, Eigen::MatrixXd::Zero(1, 1)); }, {"at least 2"});
  Eigen::VectorXd t3(3);
  t3 << 0, 1, 2;
  test::expect_input_error(
      [&] { kochanek_bartels_tangents(t3, Eigen::MatrixXd::Zero(3, 1), std::vector<KbParams>(2)); },
      {"params", "2 parameter sets for 3 knots"});
  test::expect_input_error(
      [&] {
        kochanek_bartels_tangents(t3, Eigen::MatrixXd::Zero(3, 1), KbParams{0, std::nan(""), 0});
      },
      {"continuity", "not finite"});
}

}  // namespace
}  // namespace animkit::curves
