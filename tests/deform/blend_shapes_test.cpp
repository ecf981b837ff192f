// Blend shapes in delta form: x = x0 + Σ w_i Δ_i, sparse storage.
#include <gtest/gtest.h>

#include <random>

#include "../test_support.h"
#include "animkit/deform/blend_shapes.h"

namespace animkit {
namespace {

Points random_points(int n, std::mt19937& rng, float scale = 1) {
  std::uniform_real_distribution<float> u(-scale, scale);
  Points p(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) p(i, c) = u(rng);
  return p;
}

// Dense deltas with only some rows non-zero.
Points sparse_deltas(int n, std::mt19937& rng, int every) {
  Points d = Points::Zero(n, 3);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  for (int i = 0; i < n; i += every) d.row(i) << u(rng), u(rng), u(rng);
  return d;
}

TEST(MakeSparseTarget, SkipsZeroRows) {
  Points d = Points::Zero(6, 3);
  d.row(1) << 1, 0, 0;
  d.row(4) << 0, 0, -2;
  const MorphTarget t = make_sparse_target(d, Points(), "Smile");
  EXPECT_EQ(t.name, "Smile");
  EXPECT_EQ(t.indices, (std::vector<uint32_t>{1, 4}));
  ASSERT_EQ(t.position_deltas.rows(), 2);
  EXPECT_EQ(t.position_deltas.row(0), Eigen::RowVector3f(1, 0, 0));
  EXPECT_EQ(t.position_deltas.row(1), Eigen::RowVector3f(0, 0, -2));
  EXPECT_EQ(t.normal_deltas.rows(), 0);
}

TEST(MakeSparseTarget, KeepsRowsThatOnlyMoveNormals) {
  Points d = Points::Zero(4, 3), n = Points::Zero(4, 3);
  d.row(0) << 1, 1, 1;
  n.row(2) << 0, 0.5f, 0;
  const MorphTarget t = make_sparse_target(d, n);
  EXPECT_EQ(t.indices, (std::vector<uint32_t>{0, 2}));
  ASSERT_EQ(t.normal_deltas.rows(), 2);
  EXPECT_EQ(t.position_deltas.row(1), Eigen::RowVector3f(0, 0, 0));
  EXPECT_EQ(t.normal_deltas.row(1), Eigen::RowVector3f(0, 0.5f, 0));
}

TEST(MakeSparseTarget, AllZeroTargetIsEmpty) {
  const MorphTarget t = make_sparse_target(Points::Zero(10, 3), Points());
  EXPECT_TRUE(t.indices.empty());
  EXPECT_EQ(t.position_deltas.rows(), 0);
}

TEST(BlendShapes, HalfWeightMovesHalfTheDelta) {
  std::mt19937 rng(1);
  const Points base = random_points(50, rng);
  const Points d = sparse_deltas(50, rng, 3);
  const MorphTarget t = make_sparse_target(d, Points());
  const std::vector<MorphTarget> targets{t};
  const std::vector<float> w{0.5f};
  Points out;
  apply_blend_shapes(base, targets, w, out);
  ASSERT_EQ(out.rows(), base.rows());
  for (int i = 0; i < 50; ++i) {
    const Eigen::RowVector3f expected = base.row(i) + 0.5f * d.row(i);
    EXPECT_TRUE(out.row(i).isApprox(expected, 1e-6f)) << i;
    if (d.row(i).isZero(0)) EXPECT_EQ(out.row(i), base.row(i)) << "untouched vertex " << i << " moved";
  }
}

TEST(BlendShapes, SparseEqualsDense) {
  std::mt19937 rng(2);
  const int n = 200;
  const Points base = random_points(n, rng);
  const std::vector<Points> dense{sparse_deltas(n, rng, 2), sparse_deltas(n, rng, 5), sparse_deltas(n, rng, 1)};
  std::vector<MorphTarget> targets;
  for (const Points& d : dense) targets.push_back(make_sparse_target(d, Points()));
  const std::vector<float> w{0.3f, -0.7f, 1.25f};
  Points out;
  apply_blend_shapes(base, targets, w, out);
  Points expected = base;
  for (size_t i = 0; i < dense.size(); ++i) expected += w[i] * dense[i];
  EXPECT_LT((out - expected).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(BlendShapes, ZeroWeightsLeaveTheBase) {
  std::mt19937 rng(3);
  const Points base = random_points(30, rng);
  const std::vector<MorphTarget> targets{make_sparse_target(sparse_deltas(30, rng, 1), Points()),
                                         make_sparse_target(sparse_deltas(30, rng, 2), Points())};
  Points out;
  apply_blend_shapes(base, targets, std::vector<float>{0, 0}, out);
  EXPECT_EQ(out, base);
  apply_blend_shapes(base, targets, std::vector<float>{}, out);  // no weights at all
  EXPECT_EQ(out, base);
  apply_blend_shapes(base, {}, std::vector<float>{1, 1}, out);  // no targets
  EXPECT_EQ(out, base);
}

TEST(BlendShapes, FewerWeightsThanTargetsUsesTheGivenOnes) {
  Points base = Points::Zero(2, 3);
  Points d0 = Points::Zero(2, 3), d1 = Points::Zero(2, 3);
  d0.row(0) << 1, 0, 0;
  d1.row(1) << 0, 1, 0;
  const std::vector<MorphTarget> targets{make_sparse_target(d0, Points()), make_sparse_target(d1, Points())};
  Points out;
  apply_blend_shapes(base, targets, std::vector<float>{2}, out);
  EXPECT_EQ(out.row(0), Eigen::RowVector3f(2, 0, 0));
  EXPECT_EQ(out.row(1), Eigen::RowVector3f(0, 0, 0));
}

TEST(BlendShapeNormals, MovedNormalsAreRenormalised) {
  Points n(3, 3);
  n << 0, 0, 1, 0, 0, 1, 1, 0, 0;
  Points dp = Points::Zero(3, 3), dn = Points::Zero(3, 3);
  dn.row(0) << 1, 0, -1;  // (0,0,1) + 1·(1,0,−1) = (1,0,0)
  dn.row(1) << 1, 0, 0;   // (0,0,1) + 0.5·... = (0.5,0,1) → normalised
  const std::vector<MorphTarget> full{make_sparse_target(dp, dn)};
  Points out;
  apply_blend_shape_normals(n, full, std::vector<float>{1}, out);
  EXPECT_TRUE(out.row(0).isApprox(Eigen::RowVector3f(1, 0, 0), 1e-6f)) << out.row(0);
  EXPECT_TRUE(out.row(1).isApprox(Eigen::RowVector3f(1, 0, 1).normalized(), 1e-6f)) << out.row(1);
  EXPECT_EQ(out.row(2), n.row(2));
  apply_blend_shape_normals(n, full, std::vector<float>{0.5f}, out);
  EXPECT_TRUE(out.row(1).isApprox(Eigen::RowVector3f(0.5f, 0, 1).normalized(), 1e-6f));
  apply_blend_shape_normals(n, full, std::vector<float>{0}, out);
  EXPECT_EQ(out, n);
}

}  // namespace
}  // namespace animkit
