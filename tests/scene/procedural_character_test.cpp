// The built-in procedural character: rig, skin weights, blend shape, walk clip, loop closure.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "../test_support.h"
#include "animkit/scene/pose.h"
#include "animkit/scene/procedural_character.h"

namespace animkit {
namespace {

Vec3 origin(const Mat4& m) { return m.block<3, 1>(0, 3); }

class ProceduralCharacter : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = new Scene(make_procedural_character()); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static const Scene& scene() { return *scene_; }
  static Scene* scene_;
};
Scene* ProceduralCharacter::scene_ = nullptr;

TEST_F(ProceduralCharacter, RigHasAtLeastFifteenJointsInParentFirstOrder) {
  const Scene& s = scene();
  ASSERT_EQ(s.skins.size(), 1u);
  EXPECT_GE(s.skins[0].joints.size(), 15u);
  EXPECT_NO_THROW(s.skeleton.validate());
  EXPECT_EQ(s.skeleton.size(), static_cast<int>(s.nodes.size()));
  std::set<std::string> names;
  for (int j : s.skins[0].joints) names.insert(s.nodes[j].name);
  EXPECT_EQ(names.size(), s.skins[0].joints.size()) << "joint names are unique";
  for (const char* n : {"Hips", "Head", "LeftHand", "RightFoot"}) EXPECT_TRUE(names.count(n)) << n;
  // Inverse bind matrices invert the rest world matrices: the rest pose is the bind pose.
  const PosedScene rest = test::rest_pose(s);
  for (size_t k = 0; k < s.skins[0].joints.size(); ++k)
    EXPECT_TRUE((rest.node_world[s.skins[0].joints[k]] * s.skins[0].inverse_bind[k]).isIdentity(1e-5f)) << k;
}

TEST_F(ProceduralCharacter, SkinWeightsAreSmoothAndNormalised) {
  const Scene& s = scene();
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.meshes[0].primitives.size(), 1u);
  const Primitive& p = s.meshes[0].primitives[0];
  ASSERT_GT(p.vertex_count(), 1000u);
  EXPECT_EQ(p.normals.rows(), p.positions.rows());
  ASSERT_GT(p.influences.per_vertex, 0);
  EXPECT_LE(p.influences.per_vertex, 4);
  const int K = p.influences.per_vertex;
  size_t shared = 0;
  for (size_t v = 0; v < p.vertex_count(); ++v) {
    double sum = 0;
    int nonzero = 0;
    for (int k = 0; k < K; ++k) {
      const float w = p.influences.weights[K * v + k];
      ASSERT_GE(w, 0);
      sum += w;
      nonzero += w > 0;
      ASSERT_LT(p.influences.joints[K * v + k], s.skins[0].joints.size());
    }
    ASSERT_NEAR(sum, 1.0, 1e-5) << "vertex " << v;
    ASSERT_LE(nonzero, 4);
    shared += nonzero >= 2;
  }
  EXPECT_GT(shared, p.vertex_count() / 10) << "smooth skinning: many vertices blend two or more joints";
  for (uint32_t i : p.indices) ASSERT_LT(i, p.vertex_count());
  EXPECT_EQ(p.indices.size() % 3, 0u);
  EXPECT_TRUE(p.positions.allFinite());
  for (Eigen::Index r = 0; r < p.normals.rows(); ++r) ASSERT_NEAR(p.normals.row(r).norm(), 1.0f, 1e-5f);
}

TEST_F(ProceduralCharacter, HasOneBlendShapeThatMovesTheChest) {
  const Scene& s = scene();
  ASSERT_EQ(s.meshes[0].target_count(), 1u);
  const MorphTarget& t = s.meshes[0].primitives[0].targets[0];
  EXPECT_EQ(t.name, "Breathe");
  EXPECT_GT(t.indices.size(), 10u);
  EXPECT_LT(t.indices.size(), s.meshes[0].primitives[0].vertex_count() / 2) << "a local shape, stored sparse";
  EXPECT_LE(t.position_deltas.rowwise().norm().maxCoeff(), 0.0251f);
  EXPECT_GT(t.position_deltas.rowwise().norm().maxCoeff(), 0.01f);
}

TEST_F(ProceduralCharacter, WalkClipHasCubicTranslationAndRotationTracks) {
  const Scene& s = scene();
  ASSERT_EQ(s.clips.size(), 1u);
  const Clip& walk = s.clips[0];
  EXPECT_EQ(walk.name, "Walk");
  EXPECT_FLOAT_EQ(walk.start_time(), 0.0f);
  EXPECT_FLOAT_EQ(walk.duration(), 1.0f);
  int cubic_t = 0, cubic_r = 0, weights = 0;
  for (const Track& t : walk.tracks) {
    EXPECT_NO_THROW(t.validate("", "Walk"));
    cubic_t += t.path == TrackPath::Translation && t.interpolation == Interpolation::CubicSpline;
    cubic_r += t.path == TrackPath::Rotation && t.interpolation == Interpolation::CubicSpline;
    weights += t.path == TrackPath::Weights;
  }
  EXPECT_GE(cubic_t, 1);
  EXPECT_GE(cubic_r, 10);
  EXPECT_EQ(weights, 1);
}

TEST_F(ProceduralCharacter, LoopCloses) {
  const Scene& s = scene();
  const Clip& walk = s.clips[0];
  PoseWorkspace wa, wb;
  PosedScene a, b;
  pose_scene(s, &walk, walk.start_time(), {}, wa, a);
  pose_scene(s, &walk, walk.end_time(), {}, wb, b);
  EXPECT_LT(test::max_pose_difference(a, b), 1e-5);
  // Looping playback is continuous across the seam, and periodic.
  PoseOptions loop;
  loop.extrapolation = Extrapolation::Loop;
  pose_scene(s, &walk, walk.end_time() - 1e-4f, loop, wa, a);
  pose_scene(s, &walk, walk.end_time() + 1e-4f, loop, wb, b);
  EXPECT_LT(test::max_pose_difference(a, b), 1e-3);
  pose_scene(s, &walk, 0.3f, loop, wa, a);
  pose_scene(s, &walk, 2.3f, loop, wb, b);
  EXPECT_LT(test::max_pose_difference(a, b), 1e-5);
}

TEST_F(ProceduralCharacter, WalkActuallyMovesTheLegsAndBreathes) {
  const Scene& s = scene();
  PoseWorkspace ws;
  PosedScene a, b;
  pose_scene(s, &s.clips[0], 0.25f, {}, ws, a);
  pose_scene(s, &s.clips[0], 0.75f, {}, ws, b);
  const int foot = s.skeleton.find("LeftFoot");
  ASSERT_GE(foot, 0);
  const int foot_node = s.node_of_joint[foot];
  EXPECT_GT((origin(a.node_world[foot_node]) - origin(b.node_world[foot_node])).norm(), 0.1f);
  pose_scene(s, &s.clips[0], 0.5f, {}, ws, a);
  const int body = s.joint_of_node[s.nodes.size() - 1];
  ASSERT_EQ(ws.weights[body].size(), 1u);
  EXPECT_NEAR(ws.weights[body][0], 1.0f, 1e-6f);  // breathe weight peaks half-way
  EXPECT_TRUE(test::all_finite(a));
}

TEST_F(ProceduralCharacter, Deterministic) {
  const Scene again = make_procedural_character();
  const Primitive& a = scene().meshes[0].primitives[0];
  const Primitive& b = again.meshes[0].primitives[0];
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.influences.weights, b.influences.weights);
  EXPECT_EQ(scene().clips[0].tracks.size(), again.clips[0].tracks.size());
  for (size_t i = 0; i < again.clips[0].tracks.size(); ++i)
    EXPECT_EQ(scene().clips[0].tracks[i].values, again.clips[0].tracks[i].values);
}

TEST(ProceduralCharacterOptions, RingSegmentsChangeTheMesh) {
  CharacterOptions o;
  o.ring_segments = 8;
  const Scene coarse = make_procedural_character(o);
  const Scene normal = make_procedural_character();
  EXPECT_LT(coarse.meshes[0].primitives[0].vertex_count(), normal.meshes[0].primitives[0].vertex_count());
  o = {};
  o.cycle_seconds = 2.0f;
  EXPECT_FLOAT_EQ(make_procedural_character(o).clips[0].duration(), 2.0f);
}

}  // namespace
}  // namespace animkit
