// How an ASF's bones turn, as the solve keeps them: CMU subject 01's hinges and still links.
#include "animkit/mocap/joint_freedom.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "../test_support.h"

namespace animkit::mocap {
namespace {

TEST(JointFreedom, CmuSkeletonsDofBecomeHingesBallsAndStillJoints) {
  const std::string path = test::shared_path("data/markers/cmu_01_01/01.asf");
  const SkeletonSource source = load_skeleton_source(path);
  ASSERT_TRUE(source.asf);
  const Skeleton& sk = source.scene.skeleton;
  const std::vector<JointFreedom> joints = skeleton_joint_freedoms(source);
  ASSERT_EQ(static_cast<int>(joints.size()), sk.size());
  auto of = [&](const char* name) {
    const int j = sk.find(name);
    EXPECT_GE(j, 0) << name;
    return joints[j];
  };
  EXPECT_EQ(of("lhipjoint").kind, JointFreedom::Kind::Fixed);  // no dof line
  EXPECT_EQ(of("lfemur").kind, JointFreedom::Kind::Ball);      // rx ry rz
  EXPECT_EQ(of("lclavicle").kind, JointFreedom::Kind::Ball);   // ry rz: a ball, the nearest the tracker has
  EXPECT_EQ(of("ltoes_end").kind, JointFreedom::Kind::Fixed);  // a tip
  // ltibia: "dof rx", "axis 0 0 20 XYZ": about the local x axis turned 20° about z.
  const JointFreedom knee = of("ltibia");
  ASSERT_EQ(knee.kind, JointFreedom::Kind::Hinge);
  const double a = 20 * M_PI / 180;
  EXPECT_LT((knee.axis - Eigen::Vector3d(std::cos(a), std::sin(a), 0)).norm(), 1e-12);
  // Formats that say nothing of their joints leave them all balls.
  EXPECT_TRUE(skeleton_joint_freedoms(load_skeleton_source(test::shared_path("data/bvh/cmu/01_01.bvh"))).empty());
}

}  // namespace
}  // namespace animkit::mocap
