// The stick figure given to a bare skeleton: each bone runs from its joint to the child joint in
// every frame (rigid binding to the parent), and the skeleton's motion is unchanged by it.
#include "animkit/scene/stick_figure.h"

#include <gtest/gtest.h>

#include "animkit/io/load.h"
#include "animkit/scene/pose.h"
#include "test_support.h"

namespace animkit {
namespace {

Vec3 world_position(const PosedScene& p, int node) { return p.node_world[node].block<3, 1>(0, 3); }

TEST(StickFigure, EveryBoneTipFollowsItsChildJointInEveryFrame) {
  const Scene bare = load_scene(test::shared_path("data/bvh/cmu/01_01.bvh"));
  Scene s = bare;
  ASSERT_TRUE(add_stick_figure(s));
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.skins.size(), 1u);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.nodes.back().mesh, 0);
  EXPECT_EQ(s.nodes.back().parent, -1);
  const Primitive& prim = s.meshes[0].primitives[0];
  EXPECT_EQ(prim.material, 0);
  ASSERT_EQ(prim.vertex_count() % 24, 0u);
  const size_t bones = prim.vertex_count() / 24;
  // A bone per parent-child pair longer than a thousandth of the longest (BVH rests without
  // rotation, so a bone is as long as its OFFSET).
  double longest = 0;
  for (const Node& n : bare.nodes)
    if (n.parent >= 0) longest = std::max<double>(longest, n.local.translation.norm());
  size_t expected = 0;
  for (const Node& n : bare.nodes) expected += n.parent >= 0 && n.local.translation.norm() > 1e-3 * longest;
  EXPECT_EQ(bones, expected);
  EXPECT_GE(bones, 25u);

  PoseWorkspace wa, wb;
  PosedScene pa, pb;
  const double diag = test::bbox_diagonal(test::rest_pose(s));
  for (float t : {0.0f, 1.3f, 7.9f, 20.0f}) {
    pose_scene(bare, &bare.clips[0], t, {}, wa, pa);
    pose_scene(s, &s.clips[0], t, {}, wb, pb);
    // The joints move exactly as before.
    for (size_t n = 0; n < bare.nodes.size(); ++n)
      EXPECT_TRUE(pa.node_world[n].isApprox(pb.node_world[n], 1e-6f)) << "node " << n << " at " << t;
    // Vertex 1 of each bone's first face and vertex 0 of its second are the tip; the first
    // face's vertex 0 is the base, at the parent joint.
    const Points& v = pb.meshes[0].primitives[0].positions;
    for (size_t b = 0; b < bones; ++b) {
      const Vec3 base = v.row(b * 24).transpose(), tip = v.row(b * 24 + 3).transpose();
      double best_base = 1e9, best_tip = 1e9;
      for (size_t n = 0; n < bare.nodes.size(); ++n) {
        best_base = std::min<double>(best_base, (world_position(pb, n) - base).norm());
        best_tip = std::min<double>(best_tip, (world_position(pb, n) - tip).norm());
      }
      EXPECT_LT(best_base, 1e-5 * diag) << "bone " << b << " at " << t;
      EXPECT_LT(best_tip, 1e-5 * diag) << "bone " << b << " at " << t;
    }
  }
}

TEST(StickFigure, ASkeletonWithoutBonesIsLeftAlone) {
  Scene s;
  s.nodes.resize(1);
  s.build_skeleton();
  EXPECT_FALSE(add_stick_figure(s));
  EXPECT_TRUE(s.meshes.empty());
  EXPECT_EQ(s.nodes.size(), 1u);
}

}  // namespace
}  // namespace animkit
