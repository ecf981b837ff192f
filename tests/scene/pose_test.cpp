// Scene structure (build_skeleton, find_clip) and pose_scene on small hand-built scenes.
#include <gtest/gtest.h>

#include <numbers>

#include "../test_support.h"
#include "animkit/deform/blend_shapes.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/pose.h"

namespace animkit {
namespace {

Vec3 origin(const Mat4& m) { return m.block<3, 1>(0, 3); }

using test::expect_input_error;
constexpr float kPi = std::numbers::pi_v<float>;

Transform translate(float x, float y, float z) {
  Transform t;
  t.translation = Vec3(x, y, z);
  return t;
}

Node node(const char* name, int parent, const Transform& local = {}) {
  Node n;
  n.name = name;
  n.parent = parent;
  n.local = local;
  return n;
}

TEST(BuildSkeleton, KeepsParentFirstOrder) {
  Scene s;
  s.nodes = {node("a", -1), node("b", 0), node("c", 1), node("d", 0)};
  s.build_skeleton();
  EXPECT_EQ(s.joint_of_node, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(s.node_of_joint, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_NO_THROW(s.skeleton.validate());
}

TEST(BuildSkeleton, ReordersChildrenListedBeforeTheirParents) {
  Scene s;
  s.nodes = {node("leaf", 2, translate(0, 0, 1)), node("root", -1, translate(1, 0, 0)),
             node("mid", 1, translate(0, 1, 0))};
  s.build_skeleton();
  EXPECT_NO_THROW(s.skeleton.validate());
  EXPECT_EQ(s.skeleton.names, (std::vector<std::string>{"root", "mid", "leaf"}));
  for (size_t i = 0; i < s.nodes.size(); ++i) EXPECT_EQ(s.node_of_joint[s.joint_of_node[i]], static_cast<int>(i));
  // Poses come back in node (file) order.
  const PosedScene p = test::rest_pose(s);
  EXPECT_TRUE(origin(p.node_world[0]).isApprox(Vec3(1, 1, 1)));
  EXPECT_TRUE(origin(p.node_world[2]).isApprox(Vec3(1, 1, 0)));
}

TEST(BuildSkeleton, RejectsCyclesAndBadParents) {
  Scene s;
  s.source = "cycle.gltf";
  s.nodes = {node("a", 1), node("b", 0), node("root", -1)};
  expect_input_error([&] { s.build_skeleton(); }, {"cycle.gltf", "nodes[0]", "cycle"});
  s.nodes = {node("a", -1), node("b", 7)};
  expect_input_error([&] { s.build_skeleton(); }, {"cycle.gltf", "nodes[1]", "parent index out of range"});
}

Scene with_clips() {
  Scene s;
  s.source = "clips.glb";
  s.nodes = {node("root", -1)};
  s.build_skeleton();
  for (const char* name : {"Idle", "Walk", "3"}) {
    Clip c;
    c.name = name;
    s.clips.push_back(c);
  }
  return s;
}

TEST(FindClip, ByNameThenByIndex) {
  const Scene s = with_clips();
  EXPECT_EQ(s.find_clip("Idle"), 0);
  EXPECT_EQ(s.find_clip("Walk"), 1);
  EXPECT_EQ(s.find_clip("1"), 1);
  EXPECT_EQ(s.find_clip("3"), 2);  // a clip named "3" wins over index 3 (out of range anyway)
  EXPECT_EQ(s.find_clip("0"), 0);
}

TEST(FindClip, UnknownNameListsTheClips) {
  const Scene s = with_clips();
  expect_input_error([&] { s.find_clip("Run"); },
                     {"clips.glb", "--clip Run", "no clip with that name or index", "0 \"Idle\"", "1 \"Walk\""});
  expect_input_error([&] { s.find_clip("7"); }, {"--clip 7"});
  expect_input_error([&] { s.find_clip("-1"); }, {"--clip -1"});
  expect_input_error([&] { s.find_clip("1x"); }, {"--clip 1x"});
  expect_input_error([&] { s.find_clip(""); }, {"no clip"});
  Scene none;
  none.source = "static.gltf";
  expect_input_error([&] { none.find_clip("0"); }, {"static.gltf", "has no animations"});
}

// A two-node scene: a rotating parent and an unskinned, morphing triangle under it.
Scene triangle_scene() {
  Scene s;
  s.source = "triangle";
  Transform r;
  r.rotation = Quat(Eigen::AngleAxisf(kPi / 2, Vec3::UnitZ()));
  r.translation = Vec3(0, 0, 3);
  s.nodes = {node("parent", -1, r), node("tri", 0, translate(1, 0, 0))};
  s.nodes[1].mesh = 0;
  Mesh m;
  Primitive p;
  p.positions.resize(3, 3);
  p.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  p.normals.resize(3, 3);
  p.normals << 0, 0, 1, 0, 0, 1, 0, 0, 1;
  p.indices = {0, 1, 2};
  Points d = Points::Zero(3, 3);
  d.row(2) << 0, 0, 2;
  p.targets.push_back(make_sparse_target(d, Points()));
  m.primitives.push_back(p);
  m.default_weights = {0.25f};
  s.meshes.push_back(m);
  s.build_skeleton();
  Clip c;
  c.name = "spin";
  Track tr;
  tr.target = 0;
  tr.path = TrackPath::Rotation;
  tr.width = 4;
  tr.times = {0, 1};
  const Quat q0 = Quat::Identity(), q1(Eigen::AngleAxisf(kPi / 2, Vec3::UnitZ()));
  tr.values = {q0.x(), q0.y(), q0.z(), q0.w(), q1.x(), q1.y(), q1.z(), q1.w()};
  c.tracks.push_back(tr);
  Track w;
  w.target = 1;
  w.path = TrackPath::Weights;
  w.width = 1;
  w.times = {0, 1};
  w.values = {0, 1};
  c.tracks.push_back(w);
  s.clips.push_back(c);
  return s;
}

TEST(PoseScene, UnskinnedMeshUsesItsNodeWorldAndDefaultWeights) {
  const Scene s = triangle_scene();
  const PosedScene p = test::rest_pose(s);
  ASSERT_EQ(p.meshes.size(), 1u);
  EXPECT_EQ(p.meshes[0].node, 1);
  EXPECT_EQ(p.meshes[0].mesh, 0);
  const Points& x = p.meshes[0].primitives[0].positions;
  // parent: rotate 90° about z then move up 3; tri: 1 along the parent's x → world (0, 1, 3).
  EXPECT_TRUE(x.row(0).isApprox(Eigen::RowVector3f(0, 1, 3), 1e-6f)) << x.row(0);
  EXPECT_TRUE(x.row(1).isApprox(Eigen::RowVector3f(0, 2, 3), 1e-6f)) << x.row(1);
  // vertex 2 is morphed by the default weight 0.25: (0, 1, 0.5) local → (−1, 1, 3.5).
  EXPECT_TRUE(x.row(2).isApprox(Eigen::RowVector3f(-1, 1, 3.5f), 1e-6f)) << x.row(2);
  const Points& n = p.meshes[0].primitives[0].normals;
  EXPECT_TRUE(n.row(0).isApprox(Eigen::RowVector3f(0, 0, 1), 1e-6f));
}

TEST(PoseScene, ClipDrivesRotationAndWeights) {
  const Scene s = triangle_scene();
  PoseWorkspace ws;
  PosedScene p;
  pose_scene(s, &s.clips[0], 1.0f, {}, ws, p);
  // Parent rotation now 90° (the clip's) instead of the rest 90°: same, but weight 1 → z = 2.
  EXPECT_TRUE(p.meshes[0].primitives[0].positions.row(2).isApprox(Eigen::RowVector3f(-1, 1, 5), 1e-6f))
      << p.meshes[0].primitives[0].positions.row(2);
  pose_scene(s, &s.clips[0], 0.0f, {}, ws, p);
  // Rotation identity: tri at (1, 0, 3); weight 0: vertex 2 at (1, 1, 3).
  EXPECT_TRUE(p.meshes[0].primitives[0].positions.row(2).isApprox(Eigen::RowVector3f(1, 1, 3), 1e-6f))
      << p.meshes[0].primitives[0].positions.row(2);
  // Without a clip the default weight is back (the workspace does not keep animated weights).
  pose_scene(s, nullptr, 0.0f, {}, ws, p);
  EXPECT_TRUE(p.meshes[0].primitives[0].positions.row(2).isApprox(Eigen::RowVector3f(-1, 1, 3.5f), 1e-6f));
}

TEST(PoseScene, NodesOnlyOptionSkipsMeshes) {
  const Scene s = triangle_scene();
  PoseWorkspace ws;
  PosedScene p;
  PoseOptions o;
  o.meshes = false;
  pose_scene(s, &s.clips[0], 0.5f, o, ws, p);
  EXPECT_TRUE(p.meshes.empty());
  EXPECT_EQ(p.node_world.size(), 2u);
}

TEST(PoseScene, LoopOptionWrapsTime) {
  const Scene s = triangle_scene();
  PoseWorkspace wa, wb;
  PosedScene a, b;
  PoseOptions loop;
  loop.extrapolation = Extrapolation::Loop;
  pose_scene(s, &s.clips[0], 2.25f, loop, wa, a);
  pose_scene(s, &s.clips[0], 0.25f, {}, wb, b);
  EXPECT_LT(test::max_pose_difference(a, b), 1e-6);
  pose_scene(s, &s.clips[0], 2.25f, {}, wb, b);  // clamped: the last key
  EXPECT_GT(test::max_pose_difference(a, b), 0.1);
}

TEST(PoseScene, MatrixNodesKeepTheirMatrix) {
  Scene s;
  s.nodes = {node("m", -1), node("child", 0, translate(1, 0, 0))};
  Mat4 m = Mat4::Identity();
  m(0, 0) = 2;  // non-uniform scale: not representable by the decomposed TRS of a rotation only
  m(1, 3) = 5;
  s.nodes[0].matrix = m;
  s.nodes[0].local = Transform::from_matrix(m);
  s.build_skeleton();
  const PosedScene p = test::rest_pose(s);
  EXPECT_TRUE(p.node_world[0].isApprox(m));
  EXPECT_TRUE(origin(p.node_world[1]).isApprox(Vec3(2, 5, 0)));
}

TEST(PoseScene, WorkspaceReuseAcrossClipsGivesFreshResults) {
  // One workspace alternating between Fox's three clips gives what fresh workspaces give.
  const Scene s = load_gltf(test::gltf_asset("Fox.glb"));
  ASSERT_EQ(s.clips.size(), 3u);
  PoseWorkspace shared;
  PosedScene a, b;
  for (int i = 0; i < 12; ++i) {
    const Clip& c = s.clips[i % 3];
    const float t = 0.17f * i;
    pose_scene(s, &c, t, {}, shared, a);
    PoseWorkspace fresh;
    pose_scene(s, &c, t, {}, fresh, b);
    ASSERT_EQ(test::max_pose_difference(a, b), 0.0) << c.name << " t = " << t;
  }
}

}  // namespace
}  // namespace animkit
