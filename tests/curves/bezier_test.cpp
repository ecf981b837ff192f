#include "animkit/curves/bezier.h"

#include <gtest/gtest.h>

#include "animkit/curves/hermite_spline.h"

namespace animkit::curves {
namespace {

Eigen::Matrix<double, 4, 3> controls() {
  Eigen::Matrix<double, 4, 3> B;
  B << 0, 0, 0, 1, 2, 0, 3, 2, 1, 4, 0, -1;
  return B;
}

TEST(Bezier, EndpointsAndEndTangents) {
  const auto B = controls();
  EXPECT_LT((bezier_point(B, 0.0) - B.row(0)).norm(), 1e-15);
  EXPECT_LT((bezier_point(B, 1.0) - B.row(3)).norm(), 1e-15);
  EXPECT_LT((bezier_derivative(B, 0.0) - 3 * (B.row(1) - B.row(0))).norm(), 1e-14);
  EXPECT_LT((bezier_derivative(B, 1.0) - 3 * (B.row(3) - B.row(2))).norm(), 1e-14);
}

TEST(Bezier, DerivativesMatchFiniteDifferences) {
  const auto B = controls();
  const double h = 1e-6;
  for (double u = 0.05; u < 1; u += 0.1) {
    EXPECT_LT((bezier_derivative(B, u) - (bezier_point(B, u + h) - bezier_point(B, u - h)) / (2 * h)).norm(), 1e-8);
    EXPECT_LT(
        (bezier_second_derivative(B, u) - (bezier_derivative(B, u + h) - bezier_derivative(B, u - h)) / (2 * h)).norm(),
        1e-7);
  }
}

TEST(Bezier, SplitGivesTheSameCurve) {
  const auto B = controls();
  const double c = 0.3;
  const auto [L, R] = bezier_split(B, c);
  EXPECT_LT((L.row(3) - bezier_point(B, c)).norm(), 1e-15);
  EXPECT_LT((R.row(0) - bezier_point(B, c)).norm(), 1e-15);
  for (double u = 0; u <= 1; u += 0.05) {
    EXPECT_LT((bezier_point(L, u) - bezier_point(B, c * u)).norm(), 1e-14) << u;
    EXPECT_LT((bezier_point(R, u) - bezier_point(B, c + (1 - c) * u)).norm(), 1e-14) << u;
  }
}

TEST(Bezier, DynamicSizeAndFloat) {
  Eigen::MatrixXf B(4, 1);
  B << 0, 1, 1, 0;
  EXPECT_NEAR(bezier_point(B, 0.5f)[0], 0.75f, 1e-6f);
}

TEST(Bezier, HermiteRoundTripAndSameCurve) {
  const Eigen::RowVector3d p0(1, 2, 3), m0(-1, 0, 2), p1(0, 0, 1), m1(3, 1, 0);
  const double h = 2.5;
  const auto B = hermite_to_bezier(p0, m0, p1, m1, h);
  const auto H = bezier_to_hermite(B, h);
  EXPECT_LT((H.row(0) - p0).norm(), 1e-15);
  EXPECT_LT((H.row(1) - m0).norm(), 1e-14);
  EXPECT_LT((H.row(2) - p1).norm(), 1e-15);
  EXPECT_LT((H.row(3) - m1).norm(), 1e-14);
  // The Bézier and the Hermite segment are the same curve (d/dt = d/du / h).
  Eigen::VectorXd t(2);
  t << 1, 1 + h;
  Eigen::MatrixXd P(2, 3), M(2, 3);
  P << p0, p1;
  M << m0, m1;
  const HermiteSpline s(t, P, M);
  for (double u = 0; u <= 1; u += 0.1) {
    EXPECT_LT((s.value(1 + u * h) - bezier_point(B, u)).norm(), 1e-13);
    EXPECT_LT((s.derivative(1 + u * h) - bezier_derivative(B, u) / h).norm(), 1e-13);
  }
}

}  // namespace
}  // namespace animkit::curves
