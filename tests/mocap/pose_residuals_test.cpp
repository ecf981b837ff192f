// The analytic marker residual (MarkerCost) against the automatically differentiated functor
// it replaced (MarkerResidual): same residual, same Jacobians in the quaternions' tangent
// spaces (the manifold Ceres optimises on) and the same ambient ones for the translation,
// offset and length-scale blocks, on random chains with scaled and shared-scale segments.
#include <gtest/gtest.h>

#include <random>

#include "animkit/mocap/pose_residuals.h"

using namespace animkit::mocap::detail;

namespace {

struct RandomChain {
  MarkerResidual f;
  std::vector<std::vector<double>> blocks;
};

RandomChain random_chain(std::mt19937& rng, int n, bool scaled) {
  std::normal_distribution<double> g(0.0, 1.0);
  auto quat = [&] { return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized(); };
  RandomChain c;
  int scales = 0;
  for (int k = 0; k < n; ++k) {
    MarkerResidual::Link l{Eigen::Vector3d(g(rng), g(rng), g(rng)), quat(), -1};
    // Every other segment scaled; the third and fourth share a block.
    if (scaled && k % 2 == 0) l.scale = scales++;
    if (scaled && k == 3) l.scale = c.f.chain[2].scale;
    c.f.chain.push_back(l);
  }
  c.f.observed = Eigen::Vector3d(g(rng), g(rng), g(rng));
  c.blocks.push_back({g(rng), g(rng), g(rng)});
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q = quat();
    c.blocks.push_back({q.x(), q.y(), q.z(), q.w()});
  }
  c.blocks.push_back({g(rng), g(rng), g(rng)});
  for (int k = 0; k < scales; ++k) c.blocks.push_back({1.0 + 0.2 * g(rng)});
  return c;
}

}  // namespace

TEST(MarkerCost, MatchesAutomaticDifferentiation) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 9;
    RandomChain c = random_chain(rng, n, trial % 2 == 1);
    MarkerCost analytic(c.f);
    ceres::DynamicAutoDiffCostFunction<MarkerResidual, 4> autodiff(new MarkerResidual(c.f));
    for (int size : analytic.parameter_block_sizes()) autodiff.AddParameterBlock(size);
    autodiff.SetNumResiduals(3);
    ASSERT_EQ(analytic.parameter_block_sizes(), autodiff.parameter_block_sizes());
    const size_t nb = c.blocks.size();
    ASSERT_EQ(analytic.parameter_block_sizes().size(), nb);
    std::vector<const double*> params;
    for (auto& b : c.blocks) params.push_back(b.data());
    std::vector<std::vector<double>> ja(nb), jd(nb);
    std::vector<double*> pa, pd;
    for (size_t b = 0; b < nb; ++b) {
      ja[b].assign(3 * c.blocks[b].size(), 0.0), jd[b].assign(3 * c.blocks[b].size(), 0.0);
      pa.push_back(ja[b].data()), pd.push_back(jd[b].data());
    }
    double ra[3], rd[3];
    ASSERT_TRUE(analytic.Evaluate(params.data(), ra, pa.data()));
    ASSERT_TRUE(autodiff.Evaluate(params.data(), rd, pd.data()));
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(ra[r], rd[r], 1e-12) << "trial " << trial;
    ceres::EigenQuaternionManifold manifold;
    for (size_t b = 0; b < nb; ++b) {
      const int size = static_cast<int>(c.blocks[b].size());
      Eigen::MatrixXd A =
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(ja[b].data(), 3, size);
      Eigen::MatrixXd D =
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(jd[b].data(), 3, size);
      if (b >= 1 && b <= static_cast<size_t>(n)) {  // a quaternion: compare in its tangent space
        Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
        manifold.PlusJacobian(c.blocks[b].data(), plus.data());
        A = A * plus;
        D = D * plus;
      }
      EXPECT_LT((A - D).norm(), 1e-10 * (1 + D.norm())) << "trial " << trial << ", block " << b << "\nanalytic\n"
                                                        << A << "\nautodiff\n"
                                                        << D;
    }
    // Blocks whose Jacobian is not asked for are skipped, not written.
    std::vector<double*> some(nb, nullptr);
    some[nb - 1] = pa[nb - 1];
    ASSERT_TRUE(analytic.Evaluate(params.data(), ra, some.data()));
  }
}

// A cost seen through a matrix (a joint centre measured across a hinge only): W r and W J.
TEST(MetricCost, IsTheInnerCostThroughTheMatrix) {
  std::mt19937 rng(5);
  RandomChain c = random_chain(rng, 4, true);
  Eigen::Matrix3d W;
  W << 1, 0.2, 0, 0.2, 0.5, 0.1, 0, 0.1, 0.05;
  MarkerCost inner(c.f);
  MetricCost metric(new MarkerCost(c.f), W);
  ASSERT_EQ(metric.parameter_block_sizes(), inner.parameter_block_sizes());
  const size_t nb = c.blocks.size();
  std::vector<const double*> params;
  for (auto& b : c.blocks) params.push_back(b.data());
  std::vector<std::vector<double>> ji(nb), jm(nb);
  std::vector<double*> pi, pm;
  for (size_t b = 0; b < nb; ++b) {
    ji[b].assign(3 * c.blocks[b].size(), 0.0), jm[b].assign(3 * c.blocks[b].size(), 0.0);
    pi.push_back(ji[b].data()), pm.push_back(b == 1 ? nullptr : jm[b].data());  // a block Ceres does not ask for
  }
  double ri[3], rm[3];
  ASSERT_TRUE(inner.Evaluate(params.data(), ri, pi.data()));
  ASSERT_TRUE(metric.Evaluate(params.data(), rm, pm.data()));
  EXPECT_LT((Eigen::Map<Eigen::Vector3d>(rm) - W * Eigen::Map<Eigen::Vector3d>(ri)).norm(), 1e-12);
  for (size_t b = 0; b < nb; ++b) {
    if (b == 1) continue;
    const int size = static_cast<int>(c.blocks[b].size());
    using M = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
    EXPECT_LT((Eigen::Map<M>(jm[b].data(), 3, size) - W * Eigen::Map<M>(ji[b].data(), 3, size)).norm(), 1e-12);
  }
}
