// Cage rigs (scene/cage_rig.h): a mesh bound to a cage that a clip animates — keyframed cage
// positions as one-hot morph keys, and a skinned cage — posed through pose_scene, checked
// against coordinates computed independently, affine precision, glTF round trips, bad bindings.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../deform/cage_test_util.h"
#include "../test_support.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/scene/cage_rig.h"

namespace animkit {
namespace {

struct RigInput {
  CagePoints cage, mesh_d;
  CageFaces faces;
  Points mesh;
  std::vector<uint32_t> triangles;
  RigInput() {
    box_cage(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1.5, 1), 2, cage, faces);
    CageFaces mf;
    test::icosphere(Eigen::Vector3d(0.1, 0.2, -0.1), 0.7, 2, mesh_d, mf);
    mesh = mesh_d.cast<float>();
    triangles.assign(mf.data(), mf.data() + mf.size());
  }
};

CagePoints affine(const CagePoints& P, const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  return (P * A.transpose()).rowwise() + b.transpose();
}

// The bent cage: the top half sheared and widened (not affine).
CagePoints bent(const CagePoints& C) {
  CagePoints B = C;
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    if (B(i, 1) > 0) B(i, 0) = 1.4 * B(i, 0) + 0.3 * B(i, 1);
  return B;
}

Points posed_mesh(const Scene& s, const Clip* clip, float t, int node = 0) {
  PoseWorkspace ws;
  PosedScene out;
  pose_scene(s, clip, t, {}, ws, out);
  for (const PosedMesh& pm : out.meshes)
    if (pm.node == node) return pm.primitives.at(0).positions;
  ADD_FAILURE() << "no posed mesh for node " << node;
  return {};
}

// The deformed mesh computed without the rig: coordinates in double, then W · cage.
CagePoints expected_for(const RigInput& in, const CagePoints& cage, CageMethod method = CageMethod::MeanValue) {
  const CageWeights w = compute_cage_weights(in.cage, in.faces, in.mesh_d, method, 1);
  CagePoints controls, out;
  cage_controls(method, in.cage, cage, in.faces, controls);
  deform_with_cage(w, controls, out, 1);
  return out;
}

double max_error(const Points& a, const CagePoints& b) { return (a.cast<double>() - b).rowwise().norm().maxCoeff(); }

class CageRigKeys : public ::testing::Test {
 protected:
  RigInput in;
  Eigen::Matrix3d A;
  Eigen::Vector3d b{0.4, -0.2, 1.0};
  std::vector<CagePoints> keys;
  const std::vector<float> times{0.0f, 1.0f, 2.5f};
  void SetUp() override {
    A = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix() * 1.3;
    A(0, 1) += 0.2;  // a shear too: MVC reproduces any affine map
    keys = {in.cage, affine(in.cage, A, b), bent(in.cage)};
  }
  Scene rig(CageMethod m = CageMethod::MeanValue) const {
    return make_cage_rig(in.mesh, in.triangles, in.cage, in.faces, m, times, keys, "cage", 1);
  }
};

TEST_F(CageRigKeys, TheRestPoseReturnsTheInputMesh) {
  const Scene s = rig();
  ASSERT_EQ(s.cages.size(), 1u);
  ASSERT_TRUE(s.cages[0].bound);
  EXPECT_LT(max_error(posed_mesh(s, nullptr, 0), in.mesh_d), 1e-5);
  EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], 0), in.mesh_d), 1e-5);  // key 0 is the rest cage
}

TEST_F(CageRigKeys, AtEachKeyTheMeshIsTheCoordinatesTimesThatCage) {
  const Scene s = rig();
  const double diag = cage_size(in.cage);
  for (size_t k = 0; k < keys.size(); ++k)
    EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], times[k]), expected_for(in, keys[k])), 1e-5 * diag) << "key " << k;
  // The affine key moves the mesh by the same affine map (linear precision).
  EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], times[1]), affine(in.mesh_d, A, b)), 1e-5 * diag);
}

TEST_F(CageRigKeys, BetweenKeysTheCageIsTheirLinearBlend) {
  const Scene s = rig();
  const double diag = cage_size(in.cage);
  for (float u : {0.25f, 0.5f, 0.9f}) {
    const float t = times[1] + u * (times[2] - times[1]);
    const CagePoints cage = (1.0 - u) * keys[1] + u * keys[2];
    EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], t), expected_for(in, cage)), 1e-5 * diag) << "u " << u;
  }
  // Clamped before the first and after the last key.
  EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], 10.0f), expected_for(in, keys[2])), 1e-5 * diag);
}

TEST_F(CageRigKeys, GreenCoordinatesRigReproducesASimilarity) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  keys = {in.cage, affine(in.cage, 0.8 * R, b)};
  const std::vector<float> t2{0.0f, 1.0f};
  const Scene s = make_cage_rig(in.mesh, in.triangles, in.cage, in.faces, CageMethod::Green, t2, keys, "cage", 1);
  EXPECT_EQ(s.cages[0].method, CageMethod::Green);
  EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], 1.0f), affine(in.mesh_d, 0.8 * R, b)), 1e-5 * cage_size(in.cage));
}

TEST_F(CageRigKeys, NormalsFollowTheDeformedSurface) {
  const Scene s = rig();
  PoseWorkspace ws;
  PosedScene out;
  pose_scene(s, &s.clips[0], times[1], {}, ws, out);
  const PosedPrimitive& pp = out.meshes[0].primitives[0];
  ASSERT_EQ(pp.normals.rows(), pp.positions.rows());
  // The rest mesh is a sphere: after the affine key, each normal is ∝ A⁻ᵀ × the rest normal.
  const Eigen::Matrix3d N = A.inverse().transpose();
  const Eigen::Vector3d c(0.1, 0.2, -0.1);
  double worst = 0;
  for (Eigen::Index v = 0; v < pp.normals.rows(); ++v) {
    const Eigen::Vector3d expected = (N * (in.mesh_d.row(v).transpose() - c)).normalized();
    worst =
        std::max(worst, std::acos(std::clamp(expected.dot(pp.normals.row(v).cast<double>().transpose()), -1.0, 1.0)));
  }
  EXPECT_LT(worst, 0.15);  // a level-2 icosphere's facets: vertex normals are within ~8° of exact
  EXPECT_NEAR(pp.normals.rowwise().norm().minCoeff(), 1.0, 1e-5);
}

TEST_F(CageRigKeys, RoundTripsThroughGlb) {
  const Scene s = rig();
  test::TempDir dir;
  save_gltf(s, dir.file("rig.glb"));
  const Scene r = load_scene(dir.file("rig.glb"));
  ASSERT_EQ(r.cages.size(), 1u);
  EXPECT_EQ(r.cages[0].node, s.cages[0].node);
  EXPECT_EQ(r.cages[0].cage_node, s.cages[0].cage_node);
  ASSERT_TRUE(r.cages[0].bound);
  ASSERT_EQ(r.clips.size(), 1u);
  for (float t : {0.0f, 0.4f, 1.0f, 1.7f, 2.5f})
    EXPECT_LT((posed_mesh(r, &r.clips[0], t) - posed_mesh(s, &s.clips[0], t)).cwiseAbs().maxCoeff(), 1e-6) << "t " << t;
  // Loaded without binding (structure only), then bound by hand: the same.
  Scene u = load_scene(dir.file("rig.glb"), /*bind=*/false);
  EXPECT_FALSE(u.cages[0].bound);
  EXPECT_THROW(posed_mesh(u, nullptr, 0), std::logic_error);
  bind_cages(u, 1);
  EXPECT_LT((posed_mesh(u, &u.clips[0], 1.7f) - posed_mesh(s, &s.clips[0], 1.7f)).cwiseAbs().maxCoeff(), 1e-6);
}

// A cage skinned rigidly to one joint that a clip turns by 90°: the mesh turns with it.
Scene skinned_cage_rig(const RigInput& in) {
  Scene s;
  s.source = "skinned cage";
  s.nodes.resize(3);
  s.nodes[0].name = "bone";
  s.nodes[0].local.translation = Vec3(0, 0.5f, 0);
  s.nodes[1].name = "cage";
  s.nodes[1].mesh = 1;
  s.nodes[1].skin = 0;
  s.nodes[2].name = "mesh";
  s.nodes[2].mesh = 0;
  s.meshes.resize(2);
  Primitive& mp = s.meshes[0].primitives.emplace_back();
  mp.positions = in.mesh;
  mp.indices = in.triangles;
  Primitive& cp = s.meshes[1].primitives.emplace_back();
  cp.positions = in.cage.cast<float>();
  cp.indices.assign(in.faces.data(), in.faces.data() + in.faces.size());
  cp.influences.per_vertex = 4;
  cp.influences.joints.assign(4 * cp.vertex_count(), 0);
  cp.influences.weights.assign(4 * cp.vertex_count(), 0.0f);
  for (size_t v = 0; v < cp.vertex_count(); ++v) cp.influences.weights[4 * v] = 1;
  Skin& skin = s.skins.emplace_back();
  skin.joints = {0};
  Mat4 ibm = Mat4::Identity();
  ibm(1, 3) = -0.5f;
  skin.inverse_bind = {ibm};
  s.cages.push_back({2, 1, CageMethod::MeanValue, nullptr});
  s.build_skeleton();
  Clip& clip = s.clips.emplace_back();
  clip.name = "turn";
  Track& tr = clip.tracks.emplace_back();
  tr.target = s.joint_of_node[0];
  tr.path = TrackPath::Rotation;
  tr.width = 4;
  tr.times = {0, 1};
  const float h = std::sqrt(0.5f);
  tr.values = {0, 0, 0, 1, 0, h, 0, h};  // x y z w: identity, then 90° about +Y
  return s;
}

TEST(CageRigSkinned, ASkinnedCageCarriesTheMesh) {
  RigInput in;
  Scene s = skinned_cage_rig(in);
  bind_cages(s, 1);
  const double diag = cage_size(in.cage);
  EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], 0.0f, 2), in.mesh_d), 1e-5 * diag);
  // Rotation about the bone at (0, 0.5, 0).
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d pivot(0, 0.5, 0);
  EXPECT_LT(max_error(posed_mesh(s, &s.clips[0], 1.0f, 2), affine(in.mesh_d, R, pivot - R * pivot)), 1e-5 * diag);
}

TEST(CageRigErrors, BadBindingsAreNamed) {
  RigInput in;
  {
    Scene s = skinned_cage_rig(in);
    s.cages[0].node = 1;  // bind the (skinned) cage to itself... the mesh node is skinned
    s.cages[0].cage_node = 2;
    test::expect_input_error([&] { bind_cages(s, 1); },
                             {"skinned cage", "nodes[1].extras.animkit_cage", "cannot also be skinned"});
  }
  {
    Scene s = skinned_cage_rig(in);
    s.cages[0].cage_node = 0;  // a node without a mesh
    test::expect_input_error([&] { bind_cages(s, 1); }, {"nodes[2].extras.animkit_cage.cage", "has no mesh"});
  }
  {
    Scene s = skinned_cage_rig(in);
    s.cages[0].cage_node = 2;
    test::expect_input_error([&] { bind_cages(s, 1); }, {"cannot be its own cage"});
  }
  {
    Scene s = skinned_cage_rig(in);
    s.meshes[1].primitives[0].indices.resize(s.meshes[1].primitives[0].indices.size() - 3);  // an open cage
    test::expect_input_error([&] { bind_cages(s, 1); }, {"nodes[2].extras.animkit_cage.cage", "edge"});
  }
  {
    Scene s = skinned_cage_rig(in);
    s.cages.push_back(s.cages[0]);
    test::expect_input_error([&] { bind_cages(s, 1); }, {"bound to two cages"});
  }
  {
    // Green coordinates are defined inside the cage only.
    Scene s = skinned_cage_rig(in);
    s.cages[0].method = CageMethod::Green;
    s.meshes[0].primitives[0].positions(5, 0) = 3.0f;
    test::expect_input_error([&] { bind_cages(s, 1); }, {"primitive 0", "mesh vertex 5"});
  }
}

TEST(CageRigErrors, MalformedGltfExtrasAreNamedByJsonPath) {
  RigInput in;
  test::TempDir dir;
  const Scene s = make_cage_rig(in.mesh, in.triangles, in.cage, in.faces, CageMethod::MeanValue, {}, {}, "cage", 1);
  EXPECT_TRUE(s.clips.empty());  // no keys: a static rig
  save_gltf(s, dir.file("rig.gltf"));
  nlohmann::json j = test::read_json(dir.file("rig.gltf"));
  ASSERT_EQ(j["nodes"][0]["extras"]["animkit_cage"]["cage"], 1);
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json k = j;
    edit(k);
    test::write_json(dir.file("bad.gltf"), k);
    return dir.file("bad.gltf");
  };
  test::expect_input_error(
      [&] { load_scene(with([](auto& k) { k["nodes"][0]["extras"]["animkit_cage"]["cage"] = 7; })); },
      {"bad.gltf", "nodes[0].extras.animkit_cage.cage", "out of range"});
  test::expect_input_error(
      [&] { load_scene(with([](auto& k) { k["nodes"][0]["extras"]["animkit_cage"]["cage"] = "x"; })); },
      {"nodes[0].extras.animkit_cage.cage", "must be a node index"});
  test::expect_input_error(
      [&] { load_scene(with([](auto& k) { k["nodes"][0]["extras"]["animkit_cage"]["method"] = "harmonic"; })); },
      {"nodes[0].extras.animkit_cage.method", "\"mvc\" or \"green\""});
  test::expect_input_error([&] { load_scene(with([](auto& k) { k["nodes"][0]["extras"]["animkit_cage"] = 3; })); },
                           {"nodes[0].extras.animkit_cage", "must be an object"});
}

}  // namespace
}  // namespace animkit
