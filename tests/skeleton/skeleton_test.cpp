// Transforms (TRS ↔ matrix) and the skeleton: validation, forward kinematics, rest pose.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "../test_support.h"
#include "animkit/core/transform.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit {
namespace {

using test::expect_input_error;
constexpr float kPi = std::numbers::pi_v<float>;

Quat axis_angle(float radians, const Vec3& axis) { return Quat(Eigen::AngleAxisf(radians, axis.normalized())); }

Vec3 origin(const Mat4& m) { return m.block<3, 1>(0, 3); }
Vec3 x_axis(const Mat4& m) { return m.block<3, 1>(0, 0); }

Transform make_trs(const Vec3& t, const Quat& q, const Vec3& s) {
  Transform x;
  x.translation = t;
  x.rotation = q;
  x.scale = s;
  return x;
}

// --- Transform ---------------------------------------------------------------------------

TEST(Transform, IdentityIsIdentityMatrix) { EXPECT_TRUE(Transform::identity().matrix().isApprox(Mat4::Identity(), 0)); }

TEST(Transform, MatrixIsTranslationTimesRotationTimesScale) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2, 2), s(0.2f, 3);
  for (int i = 0; i < 50; ++i) {
    const Vec3 t(u(rng), u(rng), u(rng));
    const Quat q = axis_angle(u(rng) * 1.5f, Vec3(u(rng), u(rng), u(rng)) + Vec3(0.01f, 0, 0));
    const Vec3 sc(s(rng), s(rng), s(rng));
    const Eigen::Affine3f expected = Eigen::Translation3f(t) * q * Eigen::Scaling(sc);
    const Mat4 m = make_trs(t, q, sc).matrix();
    EXPECT_TRUE(m.isApprox(expected.matrix(), 1e-6f)) << "case " << i << "\n" << m << "\nvs\n" << expected.matrix();
    // The order matters: S·R·T is a different matrix for non-uniform scale.
    const Eigen::Affine3f wrong = Eigen::Scaling(sc) * q * Eigen::Translation3f(t);
    EXPECT_FALSE(m.isApprox(wrong.matrix(), 1e-3f));
    // Bottom row is exactly (0 0 0 1).
    EXPECT_EQ(m.row(3), Eigen::RowVector4f(0, 0, 0, 1));
  }
}

TEST(Transform, MatrixAppliesScaleFirstThenRotationThenTranslation) {
  // Scale x by 2, rotate 90° about z (x → y), translate by (10, 0, 0): (1,0,0) → (10, 2, 0).
  const Mat4 m = make_trs(Vec3(10, 0, 0), axis_angle(kPi / 2, Vec3::UnitZ()), Vec3(2, 1, 1)).matrix();
  const Eigen::Vector4f p = m * Eigen::Vector4f(1, 0, 0, 1);
  EXPECT_NEAR(p.x(), 10, 1e-6);
  EXPECT_NEAR(p.y(), 2, 1e-6);
  EXPECT_NEAR(p.z(), 0, 1e-6);
}

TEST(Transform, FromMatrixRoundTrip) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-3, 3), s(0.1f, 4);
  for (int i = 0; i < 100; ++i) {
    const Transform x =
        make_trs(Vec3(u(rng), u(rng), u(rng)), axis_angle(u(rng), Vec3(u(rng), u(rng), u(rng)) + Vec3(0, 0, 0.01f)),
                 Vec3(s(rng), s(rng), s(rng)));
    const Transform y = Transform::from_matrix(x.matrix());
    EXPECT_TRUE(y.translation.isApprox(x.translation, 1e-6f)) << i;
    EXPECT_TRUE(y.scale.isApprox(x.scale, 1e-5f)) << i << ": " << y.scale.transpose() << " vs " << x.scale.transpose();
    // q and −q are the same rotation.
    EXPECT_NEAR(std::abs(y.rotation.dot(x.rotation)), 1.0f, 1e-5f) << i;
    EXPECT_NEAR(y.rotation.norm(), 1.0f, 1e-6f);
    EXPECT_TRUE(y.matrix().isApprox(x.matrix(), 1e-5f)) << i;
  }
}

TEST(Transform, FromMatrixWithReflectionStillReproducesTheMatrix) {
  Mat4 m = make_trs(Vec3(1, 2, 3), axis_angle(0.7f, Vec3(1, 1, 0)), Vec3(1, 2, 3)).matrix();
  m.col(0).head<3>() *= -1;  // a mirror
  const Transform y = Transform::from_matrix(m);
  EXPECT_NEAR(y.rotation.norm(), 1.0f, 1e-6f);
  EXPECT_LT(y.scale.x(), 0);
  EXPECT_TRUE(y.matrix().isApprox(m, 1e-5f)) << y.matrix() << "\nvs\n" << m;
}

// --- Skeleton ---------------------------------------------------------------------------

TEST(Skeleton, AddJointAndFind) {
  Skeleton sk;
  EXPECT_EQ(sk.add_joint("root", -1), 0);
  EXPECT_EQ(sk.add_joint("a", 0), 1);
  EXPECT_EQ(sk.add_joint("b", 1), 2);
  EXPECT_EQ(sk.add_joint("a", 0), 3);  // duplicate name: find() gives the first
  EXPECT_EQ(sk.size(), 4);
  EXPECT_EQ(sk.find("a"), 1);
  EXPECT_EQ(sk.find("b"), 2);
  EXPECT_EQ(sk.find("missing"), -1);
  EXPECT_NO_THROW(sk.validate());
}

TEST(Skeleton, ValidateRejectsParentAfterChild) {
  Skeleton sk;
  sk.parents = {-1, 2, 0};
  sk.names = {"root", "elbow", "shoulder"};
  sk.rest.resize(3);
  expect_input_error([&] { sk.validate(); }, {"joint 1", "elbow", "parent 2", "does not precede"});
}

TEST(Skeleton, ValidateRejectsSelfParentAndBadIndices) {
  Skeleton sk;
  sk.parents = {-1, 1};
  sk.names = {"root", "loop"};
  sk.rest.resize(2);
  expect_input_error([&] { sk.validate(); }, {"joint 1 (loop)", "parent 1"});
  sk.parents = {-2, 0};
  expect_input_error([&] { sk.validate(); }, {"joint 0 (root)", "parent -2"});
}

TEST(Skeleton, ValidateRejectsMismatchedSizes) {
  Skeleton sk;
  sk.parents = {-1, 0};
  sk.names = {"root"};
  sk.rest.resize(2);
  expect_input_error([&] { sk.validate(); }, {"skeleton", "different sizes"});
  sk.names = {"root", "child"};
  sk.rest.resize(1);
  expect_input_error([&] { sk.validate(); }, {"different sizes"});
}

// Two-bone arm in the XY plane: shoulder at the origin rotated +90° about z, elbow 1 along the
// shoulder's x, rotated +90° about z again, hand 1 along the elbow's x.
TEST(Skeleton, ForwardKinematicsTwoBoneArm) {
  Skeleton sk;
  const Quat r90 = axis_angle(kPi / 2, Vec3::UnitZ());
  sk.add_joint("shoulder", -1, make_trs(Vec3::Zero(), r90, Vec3::Ones()));
  sk.add_joint("elbow", 0, make_trs(Vec3(1, 0, 0), r90, Vec3::Ones()));
  sk.add_joint("hand", 1, make_trs(Vec3(1, 0, 0), Quat::Identity(), Vec3::Ones()));
  const std::vector<Mat4> world = rest_model_matrices(sk);
  ASSERT_EQ(world.size(), 3u);
  // shoulder x axis points along +y: elbow at (0, 1, 0); elbow's x axis along −x: hand at (−1, 1, 0).
  EXPECT_TRUE(origin(world[0]).isZero(1e-6f));
  EXPECT_TRUE(origin(world[1]).isApprox(Vec3(0, 1, 0), 1e-6f)) << origin(world[1]).transpose();
  EXPECT_NEAR((origin(world[2]) - Vec3(-1, 1, 0)).norm(), 0, 1e-6f) << origin(world[2]).transpose();
  // The hand frame is rotated 180° about z: its x axis is −x.
  EXPECT_NEAR((x_axis(world[2]) - Vec3(-1, 0, 0)).norm(), 0, 1e-6f);
  // Bone lengths are preserved by rigid transforms.
  EXPECT_NEAR((origin(world[2]) - origin(world[1])).norm(), 1, 1e-6f);

  // Now bend the elbow the other way (−90°) through local_matrices/local_to_model.
  std::vector<Transform> locals = sk.rest;
  locals[1].rotation = axis_angle(-kPi / 2, Vec3::UnitZ());
  std::vector<Mat4> lm(3), mm(3);
  local_matrices(locals, lm);
  local_to_model(sk.parents, lm, mm);
  EXPECT_NEAR((origin(mm[2]) - Vec3(1, 1, 0)).norm(), 0, 1e-6f) << origin(mm[2]).transpose();
}

TEST(Skeleton, ForwardKinematicsWithScaleAndSeveralRoots) {
  Skeleton sk;
  sk.add_joint("root", -1, make_trs(Vec3(0, 0, 5), Quat::Identity(), Vec3(2, 2, 2)));
  sk.add_joint("second_root", -1, make_trs(Vec3(3, 0, 0), Quat::Identity(), Vec3::Ones()));
  sk.add_joint("child", 0, make_trs(Vec3(1, 0, 0), Quat::Identity(), Vec3::Ones()));
  sk.add_joint("child2", 1, make_trs(Vec3(0, 1, 0), Quat::Identity(), Vec3::Ones()));
  const std::vector<Mat4> world = rest_model_matrices(sk);
  EXPECT_TRUE(origin(world[2]).isApprox(Vec3(2, 0, 5), 1e-6f));  // parent scale applies to the offset
  EXPECT_TRUE(origin(world[3]).isApprox(Vec3(3, 1, 0), 1e-6f));
  EXPECT_NEAR(x_axis(world[2]).norm(), 2, 1e-6f);  // and is inherited
}

TEST(Skeleton, RestModelMatricesMatchChainedProducts) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  Skeleton sk;
  for (int j = 0; j < 12; ++j) {
    const int parent = j == 0 ? -1 : static_cast<int>(rng() % j);
    sk.add_joint("j" + std::to_string(j), parent,
                 make_trs(Vec3(u(rng), u(rng), u(rng)), axis_angle(u(rng) * 3, Vec3(u(rng), u(rng), 1)),
                          Vec3(1 + 0.2f * u(rng), 1, 1)));
  }
  const std::vector<Mat4> world = rest_model_matrices(sk);
  for (int j = 0; j < sk.size(); ++j) {
    Mat4 expected = Mat4::Identity();
    for (int k = j; k >= 0; k = sk.parents[k]) expected = sk.rest[k].matrix() * expected;
    EXPECT_TRUE(world[j].isApprox(expected, 1e-5f)) << "joint " << j;
  }
}

}  // namespace
}  // namespace animkit
