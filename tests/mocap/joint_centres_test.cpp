// Functional joint centres against motions whose centres are known: a ball joint and a hinge
// built here, and synthetic markers on CMU's skeleton driven by CMU's own motion.
#include "animkit/mocap/joint_centres.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "../test_support.h"
#include "animkit/io/bvh.h"
#include "animkit/mocap/synthetic.h"

namespace animkit::mocap {
namespace {

// Two segments: a parent with three markers, a child with two, joined at `centre` (parent
// frame). The parent wanders; the child turns by `turn(f)` about the centre.
struct TwoSegments {
  Skeleton skeleton;
  MarkerSet set;
  MarkerTrajectories markers;
};

template <class Turn>
TwoSegments two_segments(const Eigen::Vector3d& centre, int frames, Turn turn, double noise = 0) {
  TwoSegments t;
  t.skeleton.names = {"parent", "child"};
  t.skeleton.parents = {-1, 0};
  t.skeleton.rest.resize(2);
  t.skeleton.rest[1].translation = centre.cast<float>();
  const std::vector<Eigen::Vector3d> parent_pts = {{0.1, 0, 0}, {0, 0.12, 0.02}, {-0.05, 0.02, 0.1}};
  const std::vector<Eigen::Vector3d> child_pts = {{0.03, -0.2, 0.04}, {-0.02, -0.35, -0.03}};  // child frame
  for (int k = 0; k < 5; ++k) {
    MarkerSpec s;
    s.name = "m" + std::to_string(k);
    s.joint = k < 3 ? 0 : 1;
    s.joint_name = t.skeleton.names[s.joint];
    t.set.markers.push_back(s);
    t.markers.names.push_back(s.name);
  }
  t.markers.rate = 100;
  t.markers.positions.resize(frames, 15);
  t.markers.valid.setConstant(frames, 5, true);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, noise);
  for (int f = 0; f < frames; ++f) {
    const Eigen::Isometry3d P = Eigen::Translation3d(0.01 * f, 0.5, 0.002 * f) *
                                Eigen::AngleAxisd(0.02 * f, Eigen::Vector3d(0.3, 1, 0.2).normalized());
    const Eigen::Isometry3d C = P * Eigen::Translation3d(centre) * turn(f);
    for (int k = 0; k < 5; ++k) {
      Eigen::Vector3d x = k < 3 ? P * parent_pts[k] : C * child_pts[k - 3];
      if (noise > 0) x += Eigen::Vector3d(n(rng), n(rng), n(rng));
      t.markers.positions.block<1, 3>(f, 3 * k) = x.transpose();
    }
  }
  return t;
}

std::vector<int> identity_columns(size_t n) {
  std::vector<int> c(n);
  for (size_t i = 0; i < n; ++i) c[i] = static_cast<int>(i);
  return c;
}

// Of the centre's trajectory against the truth: the worst frame's and the mean.
std::pair<double, double> errors(const JointCentre& c, const TwoSegments& t, const Eigen::Vector3d& centre) {
  double worst = 0, sum = 0;
  for (int f = 0; f < t.markers.frame_count(); ++f) {
    const Eigen::Isometry3d P = Eigen::Translation3d(0.01 * f, 0.5, 0.002 * f) *
                                Eigen::AngleAxisd(0.02 * f, Eigen::Vector3d(0.3, 1, 0.2).normalized());
    const double e = (Eigen::Vector3d(c.positions.row(f).transpose()) - P * centre).norm();
    worst = std::max(worst, e);
    sum += e;
  }
  return {worst, sum / t.markers.frame_count()};
}

TEST(JointCentres, BallJointCentreIsExactWithoutNoise) {
  const Eigen::Vector3d centre(0.02, -0.15, 0.03);
  const TwoSegments t = two_segments(centre, 200, [](int f) {
    return Eigen::AngleAxisd(0.6 * std::sin(0.05 * f), Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(0.5 * std::sin(0.031 * f), Eigen::Vector3d::UnitZ());
  });
  const auto centres = functional_joint_centres(t.skeleton, t.set, identity_columns(5), t.markers);
  ASSERT_EQ(centres.size(), 1u);
  EXPECT_EQ(centres[0].joint, 1);
  EXPECT_EQ(centres[0].cluster, 0);
  EXPECT_LT(errors(centres[0], t, centre).first, 1e-6);
  EXPECT_LT(centres[0].rms, 1e-8);
  // Two axes of turning measure every direction.
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(centres[0].information).eigenvalues();
  EXPECT_GT(lambda[0], 0.02 * lambda[2]);  // the radial direction, the weakest, is still measured
}

TEST(JointCentres, NoiseMovesTheCentreLittle) {
  const Eigen::Vector3d centre(0.02, -0.15, 0.03);
  const TwoSegments t = two_segments(
      centre, 1000,
      [](int f) {
        return Eigen::AngleAxisd(0.6 * std::sin(0.05 * f), Eigen::Vector3d::UnitX()) *
               Eigen::AngleAxisd(0.5 * std::sin(0.031 * f), Eigen::Vector3d::UnitZ());
      },
      0.002);
  const auto centres = functional_joint_centres(t.skeleton, t.set, identity_columns(5), t.markers);
  ASSERT_EQ(centres.size(), 1u);
  // 2 mm noise on 10 cm lever arms: each frame's cluster pose is a few mm off, the centre in
  // it less.
  EXPECT_LT(errors(centres[0], t, centre).second, 0.008);
  EXPECT_NEAR(centres[0].rms, 0.002 * std::sqrt(3.0), 0.002);
}

// A hinge tells where its axis is, not where along it the joint sits: the centre is right
// across the axis, and its information says the axis is not measured.
TEST(JointCentres, HingeIsMeasuredAcrossItsAxisOnly) {
  const Eigen::Vector3d centre(0.02, -0.15, 0.03), axis = Eigen::Vector3d(1, 0, 0.3).normalized();
  const TwoSegments t =
      two_segments(centre, 300, [&](int f) { return Eigen::AngleAxisd(0.8 * std::sin(0.04 * f), axis); });
  const auto centres = functional_joint_centres(t.skeleton, t.set, identity_columns(5), t.markers);
  ASSERT_EQ(centres.size(), 1u);
  const JointCentre& c = centres[0];
  const double most = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c.information_at(0)).eigenvalues()[2];
  EXPECT_LT(axis.dot(c.information_at(0) * axis), 1e-4 * most);
  const Eigen::Vector3d across = axis.cross(Eigen::Vector3d::UnitY()).normalized();
  EXPECT_GT(across.dot(c.information_at(0) * across), 0.2 * most);
  const Eigen::Isometry3d P0 = Eigen::Isometry3d(Eigen::Translation3d(0, 0.5, 0));
  const Eigen::Vector3d d = Eigen::Vector3d(c.positions.row(0).transpose()) - P0 * centre;
  EXPECT_LT((d - d.dot(axis) * axis).norm(), 1e-6);
}

TEST(JointCentres, NoTurningNoCentre) {
  const TwoSegments t =
      two_segments(Eigen::Vector3d(0, -0.1, 0), 100, [](int) { return Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()); });
  EXPECT_TRUE(functional_joint_centres(t.skeleton, t.set, identity_columns(5), t.markers).empty());
}

// Markers on CMU's skeleton (three per bone, as mocap::make_bone_marker_set places them)
// driven by CMU's 01_01: every centre found is the skeleton's joint, in the directions its
// information trusts (CMU's knees and elbows turn as hinges), relative to its best direction.
TEST(JointCentres, CmuSkeletonDrivenByCmuMotion) {
  const Scene scene = bvh_to_scene(load_bvh(test::shared_path("data/bvh/cmu/01_01.bvh")), "01_01");
  const Skeleton& sk = scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  Eigen::MatrixXd truth;
  const MarkerTrajectories m = synthesize_markers(sk, scene.clips[0], set, 120, {}, &truth);
  const auto centres = functional_joint_centres(sk, set, identity_columns(set.markers.size()), m);
  EXPECT_GE(centres.size(), 12u);
  for (const JointCentre& c : centres) {
    double worst = 0;
    for (int f = 0; f < m.frame_count(); ++f)
      if (c.valid(f)) {
        const Eigen::Matrix3d I = c.information_at(f);
        const Eigen::Vector3d d = (c.positions.row(f) - truth.block(f, 3 * c.joint, 1, 3)).transpose();
        worst = std::max(worst, std::sqrt(d.dot(I * d) / I.eigenvalues().real().maxCoeff()));
      }
    EXPECT_LT(worst, 1e-3) << sk.names[c.joint] << " in " << sk.names[c.cluster];
  }
}

}  // namespace
}  // namespace animkit::mocap

