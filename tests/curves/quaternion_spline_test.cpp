#include "animkit/curves/quaternion_spline.h"

#include <gtest/gtest.h>

#include <numbers>

#include <cmath>
#include <limits>
#include <random>

#include "test_util.h"

namespace animkit::curves {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

Quaterniond random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized();
}

/// Rotation angle between two unit quaternions (sign-independent).
double angle(const Quaterniond& a, const Quaterniond& b) { return quat_log(Quaterniond(a.conjugate() * b)).norm(); }

/// Random keys with moderate steps, some deliberately sign-flipped.
std::vector<Quaterniond> random_track(int n, std::mt19937& rng) {
  std::normal_distribution<double> g(0, 0.6);
  std::vector<Quaterniond> q{random_unit(rng)};
  for (int i = 1; i < n; ++i) {
    Quaterniond next = q.back() * quat_exp(Vector3d(g(rng), g(rng), g(rng)));
    if (i % 3 == 0) next.coeffs() = -next.coeffs();
    q.push_back(next);
  }
  return q;
}

TEST(QuaternionLogExp, RoundTripAndSmallAngles) {
  std::mt19937 rng(21);
  for (int k = 0; k < 100; ++k) {
    const Quaterniond q = random_unit(rng);
    const Quaterniond r = quat_exp(quat_log(q));
    EXPECT_NEAR(std::abs(r.coeffs().dot(q.coeffs())), 1.0, 1e-14);
    EXPECT_LE(quat_log(q).norm(), M_PI + 1e-12);
  }
  for (double a : {0.0, 1e-12, 1e-8, 1e-5, 2e-4}) {
    const Vector3d v = a * Vector3d(1, -2, 2) / 3.0;
    const Vector3d back = quat_log(quat_exp(v));
    EXPECT_LT((back - v).norm(), 1e-16 + 1e-12 * a) << a;
    EXPECT_NEAR(quat_exp(v).norm(), 1.0, 1e-15);
    EXPECT_TRUE(back.allFinite());
  }
  // Agrees with Eigen's angle-axis.
  const Eigen::AngleAxisd aa(1.3, Vector3d(0, 0.6, 0.8));
  EXPECT_LT((quat_exp(Vector3d(1.3 * aa.axis())).coeffs() - Quaterniond(aa).coeffs()).norm(), 1e-15);
}

// The track-by-track path's slerp (float) against double-precision slerp over every arc up to
// 180°, every interpolation factor: within 2e-6 in each rotation-matrix entry.
TEST(QuaternionSlerp, FastIsExactToFloatPrecisionOverEveryArc) {
  std::mt19937 rng(21);
  for (int arc = 0; arc <= 720; ++arc) {
    const double angle = arc / 720.0 * 0.9999 * std::numbers::pi;
    const Quaterniond a = random_unit(rng);
    const Vector3d axis = Vector3d(rng() % 7 - 3.0, rng() % 5 - 2.0, 1.0).normalized();
    Quaterniond b = a * Quaterniond(Eigen::AngleAxisd(angle, axis));
    if (arc % 2) b.coeffs() = -b.coeffs();
    const Eigen::Quaternionf af = a.cast<float>(), bf = b.cast<float>();
    for (int i = 0; i <= 50; ++i) {
      const double t = i / 50.0;
      const Eigen::Matrix3d exact = slerp(af.cast<double>(), bf.cast<double>(), t).toRotationMatrix();
      const Eigen::Matrix3d fast = slerp_fast(af, bf, static_cast<float>(t)).cast<double>().toRotationMatrix();
      ASSERT_LT((exact - fast).cwiseAbs().maxCoeff(), 2e-6) << "arc " << angle << ", t = " << t;
    }
  }
}

TEST(QuaternionSlerp, FastAgreesWithExact) {
  std::mt19937 rng(22);
  std::normal_distribution<double> g(0, 0.4);
  for (int k = 0; k < 200; ++k) {
    const Quaterniond a = random_unit(rng);
    const Quaterniond b = a * quat_exp(Vector3d(g(rng), g(rng), g(rng)));
    for (double t = 0; t <= 1; t += 0.1) {
      const Quaterniond e = slerp(a, b, t), f = slerp_fast(a, b, t);
      EXPECT_LT((e.coeffs() - f.coeffs()).norm(), 1e-6);
    }
  }
}

TEST(QuaternionSpline, InterpolatesKeysAndStaysUnit) {
  std::mt19937 rng(23);
  const Eigen::VectorXd t = test::random_knots(10, rng);
  const auto keys = random_track(10, rng);
  const QuaternionSpline s(t, keys);
  for (int i = 0; i < 10; ++i) EXPECT_LT(angle(s.value(t[i]), keys[i]), 1e-12) << i;
  for (double x = t[0] - 1; x < t[9] + 1; x += 0.01) EXPECT_NEAR(s.value(x).norm(), 1.0, 1e-14);
  EXPECT_LT(angle(s.value(t[0] - 5), keys[0]), 1e-14);
  EXPECT_LT(angle(s.value(t[9] + 5), keys[9]), 1e-14);
  EXPECT_EQ(s.angular_velocity(t[9] + 1).norm(), 0.0);
}

TEST(QuaternionSpline, C1AtInteriorKnots) {
  std::mt19937 rng(24);
  const Eigen::VectorXd t = test::random_knots(8, rng, 0.1, 2.0);
  const QuaternionSpline s(t, random_track(8, rng));
  const double eps = 1e-6;
  for (int i = 1; i < 7; ++i) {
    // Analytic body angular velocity just left/right of the knot equals the key velocity.
    const Vector3d wl = s.angular_velocity(t[i] - 1e-10), wr = s.angular_velocity(t[i]);
    EXPECT_LT((wl - s.angular_velocities()[i]).norm(), 1e-6) << i;
    EXPECT_LT((wr - s.angular_velocities()[i]).norm(), 1e-12) << i;
    // One-sided finite differences of the rotation itself agree (no kink).
    const Quaterniond q = s.value(t[i]);
    const Vector3d fl = quat_log(Quaterniond(s.value(t[i] - eps).conjugate() * q)) / eps;
    const Vector3d fr = quat_log(Quaterniond(q.conjugate() * s.value(t[i] + eps))) / eps;
    EXPECT_LT((fl - fr).norm(), 1e-4 * (1 + fr.norm())) << i;
    EXPECT_LT((fr - wr).norm(), 1e-4 * (1 + fr.norm())) << i;
  }
}

TEST(QuaternionSpline, AngularVelocityMatchesFiniteDifferences) {
  std::mt19937 rng(25);
  const Eigen::VectorXd t = test::random_knots(5, rng);
  const QuaternionSpline s(t, random_track(5, rng));
  const double eps = 1e-6;
  for (double x = t[0] + 0.01; x < t[4] - 0.01; x += 0.037) {
    const Vector3d fd = quat_log(Quaterniond(s.value(x - eps).conjugate() * s.value(x + eps))) / (2 * eps);
    EXPECT_LT((fd - s.angular_velocity(x)).norm(), 1e-6 * (1 + fd.norm())) << x;
  }
}

TEST(QuaternionSpline, GreatCircleAtUniformSpeedIsSlerp) {
  std::mt19937 rng(26);
  const Quaterniond base = random_unit(rng);
  const Vector3d r = Vector3d(0.3, -0.5, 0.2);  // rad/s
  // Non-uniform times, constant angular speed: every key on the same great circle.
  const Eigen::VectorXd t = test::random_knots(6, rng);
  std::vector<Quaterniond> keys;
  for (int i = 0; i < 6; ++i) keys.push_back(base * quat_exp(Vector3d((t[i] - t[0]) * r)));
  const QuaternionSpline s(t, keys);
  for (int i = 0; i < 6; ++i) EXPECT_LT((s.angular_velocities()[i] - r).norm(), 1e-12);
  for (int i = 0; i + 1 < 6; ++i)
    for (double u = 0; u <= 1; u += 0.1) {
      const double x = t[i] + u * (t[i + 1] - t[i]);
      EXPECT_LT(angle(s.value(x), slerp(keys[i], keys[i + 1], u)), 1e-12) << i << " " << u;
      EXPECT_LT((s.angular_velocity(x) - r).norm(), 1e-12);
    }
}

TEST(QuaternionSpline, BatchedSortedAndUnsortedAgree) {
  std::mt19937 rng(27);
  const Eigen::VectorXd t = test::random_knots(20, rng);
  const QuaternionSpline s(t, random_track(20, rng));
  std::uniform_real_distribution<double> u(t[0] - 1, t[19] + 1);
  std::vector<double> xs(500);
  for (double& x : xs) x = u(rng);
  std::vector<double> sorted = xs;
  std::sort(sorted.begin(), sorted.end());
  std::vector<Quaterniond> a, b;
  s.evaluate(xs, a);
  s.evaluate(sorted, b);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    EXPECT_EQ(a[k].coeffs(), s.value(xs[k]).coeffs());
    EXPECT_EQ(b[k].coeffs(), s.value(sorted[k]).coeffs());
  }
}

TEST(QuaternionSpline, HemisphereAlignmentKeepsShortArcs) {
  Eigen::VectorXd t(3);
  t << 0, 1, 2;
  std::vector<Quaterniond> keys{Quaterniond::Identity(), Quaterniond(Eigen::AngleAxisd(0.2, Vector3d::UnitZ())),
                                Quaterniond(Eigen::AngleAxisd(0.4, Vector3d::UnitZ()))};
  keys[1].coeffs() = -keys[1].coeffs();
  const QuaternionSpline s(t, keys);
  EXPECT_GE(s.keys()[0].coeffs().dot(s.keys()[1].coeffs()), 0);
  EXPECT_GE(s.keys()[1].coeffs().dot(s.keys()[2].coeffs()), 0);
  // Short way round: 0.1 rad at t = 0.5, not the long way.
  EXPECT_NEAR(angle(s.value(0.5), Quaterniond::Identity()), 0.1, 1e-12);
}

TEST(QuaternionSpline, BadInputThrows) {
  Eigen::VectorXd t(2);
  t << 0, 1;
  std::vector<Quaterniond> one{Quaterniond::Identity()};
  test::expect_input_error([&] { QuaternionSpline(t, one); }, {"keys", "1 rotations for 2 knots"});
  std::vector<Quaterniond> zero{Quaterniond::Identity(), Quaterniond(0, 0, 0, 0)};
  test::expect_input_error([&] { QuaternionSpline(t, zero); }, {"key 1", "zero length"});
  std::vector<Quaterniond> nan{Quaterniond::Identity(), Quaterniond(std::nan(""), 0, 0, 0)};
  test::expect_input_error([&] { QuaternionSpline(t, nan); }, {"key 1", "not finite"});
  std::vector<Quaterniond> ok{Quaterniond::Identity(), Quaterniond::Identity()};
  test::expect_input_error([&] { QuaternionSpline(t, ok, std::vector<Vector3d>(1, Vector3d::Zero())); },
                           {"angular_velocities", "1 velocities for 2 keys"});
  t << 1, 0;
  test::expect_input_error([&] { QuaternionSpline(t, ok); }, {"knot 1", "strictly increasing"});
  Eigen::VectorXd empty(0);
  test::expect_input_error([&] { QuaternionSpline(empty, {}); }, {"at least 1"});
}

}  // namespace
}  // namespace animkit::curves
