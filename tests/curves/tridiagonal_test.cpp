#include "animkit/curves/tridiagonal.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "test_util.h"

namespace animkit::curves {
namespace {

TEST(Tridiagonal, MatchesDenseSolveOnRandomDominantSystems) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int n : {1, 2, 3, 10, 57}) {
    Eigen::VectorXd a(n), b(n), c(n);
    Eigen::MatrixXd d(n, 3), A = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      a[i] = i > 0 ? u(rng) : 0.0;
      c[i] = i + 1 < n ? u(rng) : 0.0;
      b[i] = (std::abs(a[i]) + std::abs(c[i]) + 0.5) * (u(rng) < 0 ? -1 : 1);
      A(i, i) = b[i];
      if (i > 0) A(i, i - 1) = a[i];
      if (i + 1 < n) A(i, i + 1) = c[i];
      for (int k = 0; k < 3; ++k) d(i, k) = u(rng);
    }
    const Eigen::MatrixXd x = solve_tridiagonal<double>(a, b, c, d);
    const Eigen::MatrixXd ref = A.partialPivLu().solve(d);
    EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-12) << "n = " << n;
  }
}

TEST(Tridiagonal, FloatInstantiation) {
  Eigen::VectorXf a(3), b(3), c(3);
  a << 0, 1, 1;
  b << 4, 4, 4;
  c << 1, 1, 0;
  Eigen::MatrixXf d(3, 1);
  d << 5, 6, 5;  // solution (1, 1, 1)
  const Eigen::MatrixXf x = solve_tridiagonal<float>(a, b, c, d);
  EXPECT_NEAR(x(0), 1.f, 1e-6f);
  EXPECT_NEAR(x(1), 1.f, 1e-6f);
  EXPECT_NEAR(x(2), 1.f, 1e-6f);
}

TEST(Tridiagonal, RejectsBadInput) {
  Eigen::VectorXd a = Eigen::VectorXd::Zero(3), b = Eigen::VectorXd::Ones(3), c = Eigen::VectorXd::Zero(2);
  Eigen::MatrixXd d = Eigen::MatrixXd::Ones(3, 1);
  test::expect_input_error([&] { solve_tridiagonal<double>(a, b, c, d); }, {"tridiagonal", "sizes differ"});
  c = Eigen::VectorXd::Zero(3);
  b[1] = 0;
  test::expect_input_error([&] { solve_tridiagonal<double>(a, b, c, d); }, {"pivot at row 1"});
}

}  // namespace
}  // namespace animkit::curves
