// The forward-kinematics kernels (AVX-512 when the CPU has it, and the portable ones) against a
// double-precision reference: TRS → matrix for any rotation and scale (negative and non-uniform
// too), and local → model over random hierarchies (chains, several roots, bushy trees) with
// affine and non-affine local matrices.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "animkit/core/transform.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit {
namespace {

Eigen::Matrix4d trs_double(const Transform& x) {
  const Eigen::Quaterniond q = x.rotation.cast<double>();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = q.toRotationMatrix() * x.scale.cast<double>().asDiagonal();
  m.block<3, 1>(0, 3) = x.translation.cast<double>();
  return m;
}

std::vector<Transform> random_transforms(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> u(-1, 1), s(0.2f, 2.0f);
  std::normal_distribution<float> g(0, 1);
  std::vector<Transform> xs(n);
  for (int j = 0; j < n; ++j) {
    Eigen::Vector4f v(g(rng), g(rng), g(rng), g(rng));
    v.normalize();
    xs[j].rotation = Quat(v[3], v[0], v[1], v[2]);
    xs[j].translation = Vec3(u(rng), u(rng), u(rng));
    switch (j % 4) {
      case 0: xs[j].scale = Vec3::Ones(); break;
      case 1: xs[j].scale = Vec3::Constant(s(rng)); break;
      case 2: xs[j].scale = Vec3(s(rng), s(rng), s(rng)); break;
      default: xs[j].scale = Vec3(-s(rng), s(rng), -s(rng)); break;  // negative: mirrors
    }
  }
  return xs;
}

bool bottom_row_is_exact(const Mat4& m) {
  // Bit patterns: +0, +0, +0, 1.
  return std::signbit(m(3, 0)) == false && m(3, 0) == 0 && std::signbit(m(3, 1)) == false && m(3, 1) == 0 &&
         std::signbit(m(3, 2)) == false && m(3, 2) == 0 && m(3, 3) == 1.0f;
}

class FkKernels : public ::testing::TestWithParam<bool> {};  // parameter: AVX-512 wanted

TEST_P(FkKernels, LocalMatricesEqualTrsInDouble) {
  std::mt19937 rng(1);
  const std::vector<Transform> xs = random_transforms(rng, 1000);
  std::vector<Mat4> m(xs.size());
  detail::local_matrices_with(xs, m, GetParam());
  double worst = 0;
  for (size_t j = 0; j < xs.size(); ++j) {
    const double e = (m[j].cast<double>() - trs_double(xs[j])).cwiseAbs().maxCoeff();
    worst = std::max(worst, e);
    ASSERT_LT(e, 1e-6) << "joint " << j;
    ASSERT_TRUE(bottom_row_is_exact(m[j])) << "joint " << j << "\n" << m[j];
    // trs_matrix (the scalar formula) agrees to float rounding.
    ASSERT_TRUE(m[j].isApprox(trs_matrix(xs[j].translation, xs[j].rotation, xs[j].scale), 1e-6f));
  }
  std::printf("  max |Δ| against double TRS: %.2e\n", worst);
}

TEST_P(FkKernels, LocalMatricesLeaveTheRestOfTheOutputAlone) {
  std::mt19937 rng(2);
  const std::vector<Transform> xs = random_transforms(rng, 5);
  std::vector<Mat4> m(7, Mat4::Constant(42));
  detail::local_matrices_with(xs, m, GetParam());
  EXPECT_EQ(m[5], Mat4::Constant(42));
  EXPECT_EQ(m[6], Mat4::Constant(42));
}

std::vector<int> random_hierarchy(std::mt19937& rng, int n, int kind) {
  std::vector<int> parents(n);
  for (int j = 0; j < n; ++j) {
    switch (kind) {
      case 0: parents[j] = j - 1; break;                                      // one chain
      case 1: parents[j] = j == 0 ? -1 : static_cast<int>(rng() % j); break;  // bushy
      case 2: parents[j] = j % 10 == 0 ? -1 : j - 1 - static_cast<int>(rng() % std::min(j % 10, 3)); break;  // roots
      default: parents[j] = j == 0 ? -1 : 0; break;                                                          // star
    }
  }
  return parents;
}

TEST_P(FkKernels, LocalToModelEqualsSequentialProductInDouble) {
  std::mt19937 rng(3);
  for (int kind = 0; kind < 4; ++kind)
    for (bool projective : {false, true}) {
      const int n = 97;
      const std::vector<int> parents = random_hierarchy(rng, n, kind);
      std::vector<Transform> xs = random_transforms(rng, n);
      for (Transform& x : xs) x.scale = x.scale.cwiseSign().cwiseMax(-1.0f);  // keep a chain's scale bounded
      std::vector<Mat4> locals(n), models(n);
      detail::local_matrices_with(xs, locals, false);
      std::uniform_real_distribution<float> u(-0.01f, 0.01f);
      if (projective)  // a general bottom row on some locals: the general product
        for (int j = 1; j < n; j += 3) locals[j].row(3) = Eigen::RowVector4f(u(rng), u(rng), u(rng), 1 + u(rng));
      detail::local_to_model_with(parents, locals, models, GetParam());
      std::vector<Eigen::Matrix4d> ref(n);
      double worst = 0;
      for (int j = 0; j < n; ++j) {
        ref[j] =
            parents[j] < 0 ? locals[j].cast<double>() : Eigen::Matrix4d(ref[parents[j]] * locals[j].cast<double>());
        const double e =
            (models[j].cast<double>() - ref[j]).cwiseAbs().maxCoeff() / std::max(1.0, ref[j].cwiseAbs().maxCoeff());
        worst = std::max(worst, e);
        ASSERT_LT(e, 2e-5) << "hierarchy " << kind << " joint " << j;
        if (!projective) ASSERT_TRUE(bottom_row_is_exact(models[j])) << "joint " << j << "\n" << models[j];
      }
      std::printf("  hierarchy %d%s: max relative |Δ| %.2e\n", kind, projective ? " (projective locals)" : "", worst);
    }
}

TEST_P(FkKernels, KernelsAgreeWithEachOther) {
  std::mt19937 rng(4);
  const int n = 64;
  const std::vector<int> parents = random_hierarchy(rng, n, 2);
  const std::vector<Transform> xs = random_transforms(rng, n);
  std::vector<Mat4> la(n), lb(n), ma(n), mb(n);
  detail::local_matrices_with(xs, la, GetParam());
  detail::local_matrices_with(xs, lb, false);
  detail::local_to_model_with(parents, la, ma, GetParam());
  detail::local_to_model_with(parents, lb, mb, false);
  for (int j = 0; j < n; ++j) {
    EXPECT_TRUE(la[j].isApprox(lb[j], 1e-6f)) << j;
    EXPECT_TRUE(ma[j].isApprox(mb[j], 1e-5f)) << j;
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, FkKernels, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "AVX512" : "Portable"; });

TEST(FkKernels, ReportsTheKernelInUse) {
  std::printf("  FK kernels on this CPU: %s\n", detail::fk_uses_avx512() ? "AVX-512" : "portable");
}

}  // namespace
}  // namespace animkit
