// Euler angles: every intrinsic order (Tait–Bryan and proper) round-trips, the other solution is
// the same rotation, the near solution follows a continuous motion, and bad orders are errors.
#include <gtest/gtest.h>

#include <numbers>

#include "../test_support.h"
#include "animkit/core/euler.h"

namespace animkit {
namespace {

const EulerAxes kOrders[] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0},
                             {0, 1, 0}, {0, 2, 0}, {1, 0, 1}, {1, 2, 1}, {2, 0, 2}, {2, 1, 2}};

TEST(Euler, EveryOrderRoundTripsAndBothSolutionsAreTheRotation) {
  for (const EulerAxes& axes : kOrders)
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d a = Eigen::Vector3d::Random() * 3.0;
      const Eigen::Quaterniond q = quaternion_from_euler(a, axes);
      // Intrinsic: R = R_a0(θ0)·R_a1(θ1)·R_a2(θ2), built independently from angle-axis matrices.
      const Eigen::Matrix3d R = Eigen::AngleAxisd(a[0], Eigen::Vector3d::Unit(axes[0])).toRotationMatrix() *
                                Eigen::AngleAxisd(a[1], Eigen::Vector3d::Unit(axes[1])).toRotationMatrix() *
                                Eigen::AngleAxisd(a[2], Eigen::Vector3d::Unit(axes[2])).toRotationMatrix();
      EXPECT_TRUE(q.toRotationMatrix().isApprox(R, 1e-12));
      const Eigen::Vector3d e = euler_from_quaternion(q, axes);
      EXPECT_TRUE(quaternion_from_euler(e, axes).toRotationMatrix().isApprox(R, 1e-9));
      EXPECT_TRUE(quaternion_from_euler(other_euler_solution(e, axes), axes).toRotationMatrix().isApprox(R, 1e-9));
      EXPECT_LE(e.cwiseAbs().maxCoeff(), std::numbers::pi + 1e-12);
    }
}

TEST(Euler, NearSolutionIsContinuousAcrossTurns) {
  // A joint turning three full times about its first axis: the angles unwrap, never jump.
  const EulerAxes axes = parse_euler_order("zxy");
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int k = 0; k <= 600; ++k) {
    const Eigen::Vector3d a(k * 6 * std::numbers::pi / 600, 0.3, -0.2);
    const Eigen::Vector3d e = euler_from_quaternion_near(quaternion_from_euler(a, axes), axes, prev);
    EXPECT_LT((e - a).cwiseAbs().maxCoeff(), 1e-9) << k;
    prev = e;
  }
}

TEST(Euler, OrdersAreThreeDistinctAxes) {
  EXPECT_EQ(parse_euler_order("ZXY"), (EulerAxes{2, 0, 1}));
  test::expect_input_error([] { parse_euler_order("ZX"); }, {"Euler order", "three axes"});
  test::expect_input_error([] { parse_euler_order("ZXW"); }, {"only X, Y and Z"});
  test::expect_input_error([] { parse_euler_order("ZXZ"); }, {"each axis once"});
}

}  // namespace
}  // namespace animkit
