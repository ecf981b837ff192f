// The posing pipeline on the real third-party glTF assets in shared/data/gltf (see
// shared/data/MANIFEST.md): counts, bind pose, bone lengths, morph targets, sampler ranges,
// and the two Blender exports of one animation (CUBICSPLINE/STEP vs per-frame LINEAR).
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>

#include "../test_support.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/pose.h"

namespace animkit {
namespace {

using test::gltf_asset;

Vec3 origin(const Mat4& m) { return m.block<3, 1>(0, 3); }

// --- Counts against the manifest -----------------------------------------------------------

struct Expected {
  const char* file;
  size_t nodes;
  size_t joints;  // skins[0] joint count, 0 without a skin
  size_t primitives, vertices, triangles, morph_targets;
  std::vector<const char*> clip_names;  // empty names: do not check
  double start, end;                    // of clip 0 (unused without clips)
  size_t tracks;                        // of clip 0
};

const std::vector<Expected>& manifest() {
  static const std::vector<Expected> m = {
      {"RiggedSimple.gltf", 5, 2, 1, 96, 188, 0, {""}, 0.0417, 2.0833, 6},
      {"RiggedFigure.glb", 22, 19, 1, 370, 256, 0, {""}, 0.0, 1.25, 57},
      {"CesiumMan.glb", 22, 19, 1, 3273, 4672, 0, {""}, 0.0417, 2.0, 57},
      {"SimpleSkin.gltf", 3, 2, 1, 10, 8, 0, {""}, 0.0, 5.5, 1},
      {"Fox.glb", 26, 24, 1, 1728, 576, 0, {"Survey", "Walk", "Run"}, 0.0, 3.417, 21},
      {"BrainStem.glb", 22, 18, 59, 34159, 61666, 0, {""}, 0.0, 34.88, 57},
      {"BoxAnimated.gltf", 4, 0, 2, 320, 254, 0, {""}, 0.0, 3.708, 2},
      {"AnimatedTriangle.gltf", 1, 0, 1, 3, 1, 0, {""}, 0.0, 1.0, 1},
      {"AnimatedMorphCube/AnimatedMorphCube.gltf", 1, 0, 1, 24, 12, 2, {"Square"}, 0.0, 4.2, 1},
      {"SimpleMorph/SimpleMorph.gltf", 1, 0, 1, 3, 1, 2, {""}, 0.0, 4.0, 1},
      {"MorphPrimitivesTest/MorphPrimitivesTest.gltf", 2, 0, 2, 30, 32, 1, {}, 0, 0, 0},
      {"blender/blender_arm_cubic.glb", 5, 3, 1, 600, 308, 2, {"Reach", "KeyAction"}, 1.0 / 30, 61.0 / 30, 3},
      {"blender/blender_arm_sampled.glb", 5, 3, 1, 600, 308, 2, {"Reach", "KeyAction"}, 1.0 / 30, 61.0 / 30, 9},
  };
  return m;
}

class ManifestCounts : public ::testing::TestWithParam<Expected> {};

TEST_P(ManifestCounts, MatchTheManifest) {
  const Expected& e = GetParam();
  const Scene s = load_gltf(gltf_asset(e.file));
  EXPECT_EQ(s.nodes.size(), e.nodes);
  EXPECT_EQ(s.skeleton.size(), static_cast<int>(e.nodes));
  EXPECT_NO_THROW(s.skeleton.validate());
  if (e.joints) {
    ASSERT_EQ(s.skins.size(), 1u);
    EXPECT_EQ(s.skins[0].joints.size(), e.joints);
    EXPECT_EQ(s.skins[0].inverse_bind.size(), e.joints);
  } else {
    EXPECT_TRUE(s.skins.empty());
  }
  size_t prims = 0, verts = 0, tris = 0;
  for (const Mesh& m : s.meshes) {
    prims += m.primitives.size();
    for (const Primitive& p : m.primitives) {
      verts += p.vertex_count();
      tris += p.triangle_count();
    }
  }
  EXPECT_EQ(prims, e.primitives);
  EXPECT_EQ(verts, e.vertices);
  EXPECT_EQ(tris, e.triangles);
  ASSERT_FALSE(s.meshes.empty());
  EXPECT_EQ(s.meshes[0].target_count(), e.morph_targets);
  ASSERT_EQ(s.clips.size(), e.clip_names.size());
  for (size_t i = 0; i < s.clips.size(); ++i)
    if (*e.clip_names[i]) EXPECT_EQ(s.clips[i].name, e.clip_names[i]);
  if (!s.clips.empty()) {
    EXPECT_NEAR(s.clips[0].start_time(), e.start, 1e-3);
    EXPECT_NEAR(s.clips[0].end_time(), e.end, 1e-3);
    EXPECT_EQ(s.clips[0].tracks.size(), e.tracks);
  }
}

INSTANTIATE_TEST_SUITE_P(Assets, ManifestCounts, ::testing::ValuesIn(manifest()), [](const auto& info) {
  std::string n = info.param.file;
  n = n.substr(n.rfind('/') + 1);
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
});

TEST(ManifestDetails, KeyCountsInfluencesAndNormals) {
  auto max_keys = [](const Clip& c) {
    int k = 0;
    for (const Track& t : c.tracks) k = std::max(k, t.key_count());
    return k;
  };
  EXPECT_EQ(max_keys(load_gltf(gltf_asset("CesiumMan.glb")).clips[0]), 48);
  EXPECT_EQ(max_keys(load_gltf(gltf_asset("SimpleSkin.gltf")).clips[0]), 12);
  EXPECT_EQ(max_keys(load_gltf(gltf_asset("AnimatedMorphCube/AnimatedMorphCube.gltf")).clips[0]), 127);
  EXPECT_EQ(max_keys(load_gltf(gltf_asset("RiggedFigure.glb")).clips[0]), 2);

  const Scene fox = load_gltf(gltf_asset("Fox.glb"));
  EXPECT_EQ(fox.meshes[0].primitives[0].normals.rows(), 0);  // no NORMAL attribute
  EXPECT_NEAR(fox.clips[1].duration(), 0.7083, 1e-3);
  EXPECT_NEAR(fox.clips[2].duration(), 1.158, 1e-3);
  for (const Clip& c : fox.clips) EXPECT_EQ(c.tracks.size(), 21u);

  // BrainStem: exactly one influence per vertex.
  const Scene brain = load_gltf(gltf_asset("BrainStem.glb"));
  for (const Primitive& p : brain.meshes[0].primitives) {
    ASSERT_EQ(p.influences.per_vertex, 4);
    for (size_t v = 0; v < p.vertex_count(); ++v) {
      int nonzero = 0;
      for (int k = 0; k < 4; ++k) nonzero += p.influences.weights[4 * v + k] > 0;
      ASSERT_EQ(nonzero, 1) << "vertex " << v;
    }
  }
  // RiggedSimple: at most 2 influences per vertex.
  const Scene rs = load_gltf(gltf_asset("RiggedSimple.gltf"));
  const Primitive& p = rs.meshes[0].primitives[0];
  for (size_t v = 0; v < p.vertex_count(); ++v) {
    int nonzero = 0;
    for (int k = 0; k < 4; ++k) nonzero += p.influences.weights[4 * v + k] > 0;
    EXPECT_LE(nonzero, 2);
  }
  EXPECT_EQ(rs.skins[0].skeleton, 2);
  ASSERT_TRUE(rs.nodes[0].matrix.has_value());  // Z-up → Y-up root matrix
}

// --- Bind pose ----------------------------------------------------------------------------

class BindPose : public ::testing::TestWithParam<const char*> {};

// With no clip, joint world · inverse bind is the identity up to world(mesh node) for the
// COLLADA2GLTF exports: skinned positions = world(mesh node) · p.
TEST_P(BindPose, SkinnedMeshReproducesWorldOfMeshNodeTimesP) {
  const Scene s = load_gltf(gltf_asset(GetParam()));
  const PosedScene posed = test::rest_pose(s);
  const double tol = 1e-4 * test::bbox_diagonal(posed);
  ASSERT_GT(tol, 0);
  int checked = 0;
  double worst = 0;
  for (const PosedMesh& pm : posed.meshes) {
    if (s.nodes[pm.node].skin < 0) continue;
    const Mat4& M = posed.node_world[pm.node];
    EXPECT_FALSE(M.isIdentity(1e-3f)) << "these assets' skinned mesh nodes sit under a Z_UP/matrix root";
    const Mesh& mesh = s.meshes[pm.mesh];
    for (size_t pi = 0; pi < pm.primitives.size(); ++pi) {
      const Points& in = mesh.primitives[pi].positions;
      const Points& out = pm.primitives[pi].positions;
      ASSERT_EQ(in.rows(), out.rows());
      for (Eigen::Index v = 0; v < in.rows(); ++v) {
        const Vec3 expected = M.block<3, 3>(0, 0) * in.row(v).transpose() + origin(M);
        worst = std::max(worst, static_cast<double>((out.row(v).transpose() - expected).norm()));
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
  EXPECT_LE(worst, tol) << GetParam() << ": worst " << worst << " (diag " << tol / 1e-4 << ")";
}

INSTANTIATE_TEST_SUITE_P(Collada2Gltf, BindPose,
                         ::testing::Values("RiggedSimple.gltf", "RiggedFigure.glb", "CesiumMan.glb", "BrainStem.glb"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

// --- Bone lengths and finiteness over every clip ----------------------------------------------

const char* const kAnimated[] = {"RiggedSimple.gltf",
                                 "RiggedFigure.glb",
                                 "CesiumMan.glb",
                                 "SimpleSkin.gltf",
                                 "Fox.glb",
                                 "BrainStem.glb",
                                 "BoxAnimated.gltf",
                                 "AnimatedTriangle.gltf",
                                 "AnimatedMorphCube/AnimatedMorphCube.gltf",
                                 "SimpleMorph/SimpleMorph.gltf",
                                 "blender/blender_arm_cubic.glb",
                                 "blender/blender_arm_sampled.glb"};

// Largest |s − 1| over a clip's scale tracks (0 without any).
float scale_deviation(const Clip& c) {
  float d = 0;
  for (const Track& t : c.tracks)
    if (t.path == TrackPath::Scale)
      for (float v : t.values) d = std::max(d, std::abs(v - 1));
  return d;
}

// Uniform scale of a matrix's linear part, or −1 if it is not a scaled rotation.
float uniform_scale(const Mat4& m) {
  const Eigen::Matrix3f a = m.block<3, 3>(0, 0);
  const float s = a.col(0).norm();
  const Eigen::Matrix3f r = a / s;
  if ((r.transpose() * r - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff() > 1e-4f) return -1;
  return s;
}

// A clip without (effective) scale tracks moves joints rigidly: the distance between a node and
// its parent is |local translation| × the parent's (constant) uniform world scale at any time.
// Non-unit keyframe quaternions would scale bones by |q|² (SimpleSkin's are off by 2.3e-4).
TEST(BoneLengths, PreservedThroughoutEveryClipWithoutScale) {
  int clips_checked = 0;
  for (const char* file : kAnimated) {
    SCOPED_TRACE(file);
    const Scene s = load_gltf(gltf_asset(file));
    const PosedScene rest = test::rest_pose(s);
    const double diag = test::bbox_diagonal(rest);
    for (const Clip& clip : s.clips) {
      SCOPED_TRACE(clip.name);
      if (scale_deviation(clip) > 1e-4f) continue;  // scale tracks that really scale: not this test
      ++clips_checked;
      PoseWorkspace ws;
      PosedScene posed;
      const float t0 = clip.start_time(), d = clip.duration();
      double worst = 0;
      for (int i = 0; i <= 40; ++i) {
        const float t = t0 + d * (i / 40.0f) + (i % 2 ? 0.0037f : 0.0f) * d;
        pose_scene(s, &clip, t, {}, ws, posed);
        for (size_t n = 0; n < s.nodes.size(); ++n) {
          const int p = s.nodes[n].parent;
          if (p < 0) continue;
          const float sp = uniform_scale(rest.node_world[p]);
          if (sp < 0) continue;
          const float expected = sp * ws.locals[s.joint_of_node[n]].translation.norm();
          const float got = (origin(posed.node_world[n]) - origin(posed.node_world[p])).norm();
          worst = std::max(worst, std::abs(got - expected) / (expected + 1e-2 * diag));
          ASSERT_NEAR(got, expected, 1e-4 * expected + 1e-6 * diag)
              << "node " << n << " (" << s.nodes[n].name << ") at t = " << t;
        }
      }
      std::printf("[ measured ] %s / %s: worst relative bone-length change %.2g\n", file, clip.name.c_str(), worst);
    }
  }
  EXPECT_GE(clips_checked, 14);  // every clip here: their scale tracks (if any) are 1 ± 2e-5
}

TEST(Finite, EveryAssetEveryClipInsideAndOutsideTheRange) {
  for (const char* file : kAnimated) {
    SCOPED_TRACE(file);
    const Scene s = load_gltf(gltf_asset(file));
    PoseWorkspace ws;
    PosedScene posed;
    for (const Clip& clip : s.clips) {
      for (Extrapolation ex : {Extrapolation::Clamp, Extrapolation::Loop}) {
        PoseOptions o;
        o.extrapolation = ex;
        for (int i = -3; i <= 23; ++i) {
          const float t = clip.start_time() + clip.duration() * (i / 20.0f);
          pose_scene(s, &clip, t, o, ws, posed);
          ASSERT_TRUE(test::all_finite(posed)) << clip.name << " t = " << t;
          for (const PosedMesh& pm : posed.meshes)
            for (const PosedPrimitive& pp : pm.primitives)
              for (Eigen::Index r = 0; r < pp.normals.rows(); ++r)
                ASSERT_NEAR(pp.normals.row(r).norm(), 1.0f, 1e-4f) << "normals are unit length";
        }
      }
    }
    for (SkinningMethod m : {SkinningMethod::Linear, SkinningMethod::Rigid}) {
      PoseOptions o;
      o.skinning = m;
      pose_scene(s, nullptr, 0, o, ws, posed);
      ASSERT_TRUE(test::all_finite(posed));
    }
  }
}

TEST(RigidSkinning, BrainStemIsRigidAlready) {
  // One influence per vertex: rigid and linear skinning agree at every time.
  const Scene s = load_gltf(gltf_asset("BrainStem.glb"));
  PoseWorkspace wa, wb;
  PosedScene a, b;
  PoseOptions rigid;
  rigid.skinning = SkinningMethod::Rigid;
  for (float t : {0.0f, 7.3f, 20.0f}) {
    pose_scene(s, &s.clips[0], t, {}, wa, a);
    pose_scene(s, &s.clips[0], t, rigid, wb, b);
    EXPECT_LT(test::max_pose_difference(a, b), 1e-6 * test::bbox_diagonal(a)) << t;
  }
}

// --- Morph targets --------------------------------------------------------------------------

TEST(Morph, AnimatedMorphCubeAtAKnownTime) {
  // Hand-checked (README of tools/reference): at t = 1.3333334 (key 40), w = [0.9259259, 0] and
  // vertex 2 is at (−1.00000007, −1.00000008, −0.75301214).
  const Scene s = load_gltf(gltf_asset("AnimatedMorphCube/AnimatedMorphCube.gltf"));
  EXPECT_EQ(s.meshes[0].default_weights, (std::vector<float>{0, 0}));
  PoseWorkspace ws;
  PosedScene posed;
  pose_scene(s, &s.clips[0], 1.3333334f, {}, ws, posed);
  const std::vector<float>& w = ws.weights[s.joint_of_node[0]];
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0], 0.9259259f, 1e-6f);
  EXPECT_NEAR(w[1], 0.0f, 1e-6f);
  const Points& p = posed.meshes.at(0).primitives.at(0).positions;
  EXPECT_NEAR(p(2, 0), -1.00000007, 1e-5);
  EXPECT_NEAR(p(2, 1), -1.00000008, 1e-5);
  EXPECT_NEAR(p(2, 2), -0.75301214, 1e-5);
  // At rest (weights [0, 0]) the cube is the base cube (±1 after the node's scale of 100).
  const PosedScene rest = test::rest_pose(s);
  EXPECT_NEAR(rest.meshes[0].primitives[0].positions.cwiseAbs().maxCoeff(), 1.0, 1e-5);
}

// base + Σ w_i Δ_i computed from the raw accessor bytes (test::RawGltf), then world(node) · x.
void expect_static_morph(const std::string& file, const std::vector<float>& weights) {
  const test::RawGltf raw = test::RawGltf::load(file);
  const Scene s = load_gltf(file);
  const PosedScene posed = test::rest_pose(s);
  for (const PosedMesh& pm : posed.meshes) {
    const auto& prims = raw.json["meshes"][pm.mesh]["primitives"];
    ASSERT_EQ(prims.size(), pm.primitives.size());
    const Mat4& M = posed.node_world[pm.node];
    for (size_t pi = 0; pi < prims.size(); ++pi) {
      std::vector<float> x = raw.floats(prims[pi]["attributes"]["POSITION"]);
      ASSERT_EQ(prims[pi]["targets"].size(), weights.size());
      for (size_t ti = 0; ti < weights.size(); ++ti) {
        const std::vector<float> d = raw.floats(prims[pi]["targets"][ti]["POSITION"]);
        ASSERT_EQ(d.size(), x.size());
        for (size_t k = 0; k < x.size(); ++k) x[k] += weights[ti] * d[k];
      }
      const Points& out = pm.primitives[pi].positions;
      ASSERT_EQ(static_cast<size_t>(out.rows()) * 3, x.size());
      for (Eigen::Index v = 0; v < out.rows(); ++v) {
        const Vec3 e = M.block<3, 3>(0, 0) * Vec3(x[3 * v], x[3 * v + 1], x[3 * v + 2]) + origin(M);
        EXPECT_NEAR((out.row(v).transpose() - e).norm(), 0, 1e-6) << "primitive " << pi << " vertex " << v;
      }
    }
  }
}

TEST(Morph, SimpleMorphDefaultWeightsAreHalfAndHalf) {
  const std::string file = gltf_asset("SimpleMorph/SimpleMorph.gltf");
  const Scene s = load_gltf(file);
  EXPECT_EQ(s.meshes[0].default_weights, (std::vector<float>{0.5f, 0.5f}));
  EXPECT_EQ(default_morph_weights(s, 0), (std::vector<float>{0.5f, 0.5f}));
  expect_static_morph(file, {0.5f, 0.5f});
  // The animation overrides them: sample it at its keys and compare with the raw key values.
  const test::RawGltf raw = test::RawGltf::load(file);
  const std::vector<float> times = raw.floats(4), values = raw.floats(5);
  PoseWorkspace ws;
  PosedScene posed;
  for (size_t k = 0; k < times.size(); ++k) {
    pose_scene(s, &s.clips[0], times[k], {}, ws, posed);
    const std::vector<float>& w = ws.weights[s.joint_of_node[0]];
    ASSERT_EQ(w.size(), 2u);
    EXPECT_FLOAT_EQ(w[0], values[2 * k]) << "key " << k;
    EXPECT_FLOAT_EQ(w[1], values[2 * k + 1]) << "key " << k;
  }
}

TEST(Morph, MorphPrimitivesTestEachPrimitiveHasItsOwnTarget) {
  const std::string file = gltf_asset("MorphPrimitivesTest/MorphPrimitivesTest.gltf");
  const Scene s = load_gltf(file);
  ASSERT_EQ(s.meshes.size(), 1u);
  ASSERT_EQ(s.meshes[0].primitives.size(), 2u);
  EXPECT_EQ(s.meshes[0].default_weights, (std::vector<float>{0.5f}));
  EXPECT_TRUE(s.clips.empty());
  for (const Primitive& p : s.meshes[0].primitives) {
    ASSERT_EQ(p.targets.size(), 1u);
    EXPECT_FALSE(p.targets[0].indices.empty());
    for (uint32_t i : p.targets[0].indices) EXPECT_LT(i, p.vertex_count());
  }
  EXPECT_NE(s.meshes[0].primitives[0].vertex_count(), s.meshes[0].primitives[1].vertex_count());
  expect_static_morph(file, {0.5f});
  // Half of the 0.2 bump: the highest posed vertex is 0.1 above the flat base (y = 0).
  const PosedScene posed = test::rest_pose(s);
  for (const PosedPrimitive& pp : posed.meshes[0].primitives) EXPECT_NEAR(pp.positions.col(1).maxCoeff(), 0.1f, 1e-6f);
}

TEST(Morph, NodeWeightsOverrideMeshWeights) {
  Scene s = load_gltf(gltf_asset("SimpleMorph/SimpleMorph.gltf"));
  s.nodes[0].weights = {1.0f, 0.0f};
  EXPECT_EQ(default_morph_weights(s, 0), (std::vector<float>{1.0f, 0.0f}));
  s.nodes[0].weights = {};
  s.meshes[0].default_weights = {};
  EXPECT_EQ(default_morph_weights(s, 0), (std::vector<float>{0.0f, 0.0f}));
  const PosedScene posed = test::rest_pose(s);
  EXPECT_TRUE(posed.meshes[0].primitives[0].positions.isApprox(s.meshes[0].primitives[0].positions));
}

// --- Samplers with different ranges ----------------------------------------------------------

Quat local_rotation(const PosedScene& p, const Scene& s, int node) {
  const int parent = s.nodes[node].parent;
  const Mat4 local = parent < 0 ? p.node_world[node] : Mat4(p.node_world[parent].inverse() * p.node_world[node]);
  return Transform::from_matrix(local).rotation;
}

TEST(BoxAnimated, RotationHoldsItsFirstKeyBeforeItsSamplerStarts) {
  const std::string file = gltf_asset("BoxAnimated.gltf");
  const Scene s = load_gltf(file);
  const test::RawGltf raw = test::RawGltf::load(file);
  // Sampler 0 (rotation of node 2): input accessor 6 (1.25 .. 2.5 s), output accessor 7.
  const auto& smp = raw.json["animations"][0]["samplers"][0];
  ASSERT_EQ(raw.json["animations"][0]["channels"][0]["target"]["node"], 2);
  const std::vector<float> times = raw.floats(smp["input"]), keys = raw.floats(smp["output"]);
  ASSERT_EQ(times.size(), 2u);
  EXPECT_FLOAT_EQ(times[0], 1.25f);
  const Quat first = Quat(keys[3], keys[0], keys[1], keys[2]).normalized();
  const Quat last = Quat(keys[7], keys[4], keys[5], keys[6]).normalized();
  PoseWorkspace ws;
  PosedScene posed;
  Vec3 translation_at_0;
  for (float t : {0.0f, 0.3f, 0.8f, 1.2f, 1.25f}) {
    pose_scene(s, &s.clips[0], t, {}, ws, posed);
    EXPECT_NEAR(std::abs(local_rotation(posed, s, 2).dot(first)), 1.0f, 1e-6f) << "t = " << t;
    if (t == 0) translation_at_0 = origin(posed.node_world[0]);
  }
  // Meanwhile the translation sampler (0 .. 3.708 s) is already moving node 0.
  pose_scene(s, &s.clips[0], 1.0f, {}, ws, posed);
  EXPECT_GT((origin(posed.node_world[0]) - translation_at_0).norm(), 0.1f);
  // After 1.25 s the rotation moves, and it ends on its last key.
  pose_scene(s, &s.clips[0], 1.875f, {}, ws, posed);
  EXPECT_LT(std::abs(local_rotation(posed, s, 2).dot(first)), 0.999f);
  pose_scene(s, &s.clips[0], 3.0f, {}, ws, posed);
  EXPECT_NEAR(std::abs(local_rotation(posed, s, 2).dot(last)), 1.0f, 1e-6f);
}

// --- Blender: CUBICSPLINE/STEP export vs per-frame LINEAR bake ------------------------------

// Blender baked the same animation at every frame (30 fps) for the "sampled" file, so at the
// frame times the two files should agree. Measured (Blender 3.4 export, this data):
//  * at the 5 key frames (1, 9, 25, 40, 61): 1e-7 of the model size, float rounding; there
//    the Hermite curve passes through the key values exactly, as does the STEP track;
//  * between the keys: up to 2.6e-4 of the model size (frame 33, clip "Reach"; the morph-weight
//    clip "KeyAction" agrees to 1.4e-8). That residual is in the data, not in animkit: the
//    baked keys are Blender's own evaluation of its F-curves, and the CUBICSPLINE export only
//    approximates those (Bézier handles that are not at thirds of the non-uniform key
//    intervals, per-component quaternion curves); animkit's sampling of the cubic file itself
//    agrees with three.js to 1.5e-7 (io/reference_test.cpp).
// Tolerances: 1e-5 at the key frames (sampler errors such as a missing t_d factor or a STEP
// that does not hold show up there as 1e-2 and more), 1e-3 between them (the brief's ~1e-3;
// 4x the measured 2.6e-4, which is a property of the export and will not grow).
TEST(BlenderArm, CubicAgreesWithSampledAtFrameTimes) {
  const Scene cubic = load_gltf(gltf_asset("blender/blender_arm_cubic.glb"));
  const Scene sampled = load_gltf(gltf_asset("blender/blender_arm_sampled.glb"));
  ASSERT_EQ(cubic.nodes.size(), sampled.nodes.size());
  for (size_t i = 0; i < cubic.nodes.size(); ++i) EXPECT_EQ(cubic.nodes[i].name, sampled.nodes[i].name);
  // The cubic file really has the interesting samplers.
  bool cubic_rotation = false, step_translation = false, cubic_weights = false;
  std::vector<float> key_times;
  for (const Clip& c : cubic.clips)
    for (const Track& t : c.tracks) {
      cubic_rotation |= t.path == TrackPath::Rotation && t.interpolation == Interpolation::CubicSpline;
      step_translation |= t.path == TrackPath::Translation && t.interpolation == Interpolation::Step;
      cubic_weights |= t.path == TrackPath::Weights && t.interpolation == Interpolation::CubicSpline;
      key_times = t.times;
    }
  EXPECT_TRUE(cubic_rotation);
  EXPECT_TRUE(step_translation);
  EXPECT_TRUE(cubic_weights);
  ASSERT_EQ(key_times.size(), 5u);
  for (const Clip& c : sampled.clips)
    for (const Track& t : c.tracks) EXPECT_EQ(t.interpolation, Interpolation::Linear);

  const double size = test::bbox_diagonal(test::rest_pose(sampled));
  ASSERT_GT(size, 0);
  const std::vector<int> key_frames = {1, 9, 25, 40, 61};
  for (size_t k = 0; k < 5; ++k) EXPECT_NEAR(key_times[k] * 30, key_frames[k], 1e-4);
  for (size_t ci = 0; ci < cubic.clips.size(); ++ci) {
    ASSERT_EQ(cubic.clips[ci].name, sampled.clips[ci].name);
    PoseWorkspace wa, wb;
    PosedScene a, b;
    double worst_key = 0, worst_between = 0;
    int worst_frame = 0;
    for (int frame = 1; frame <= 61; ++frame) {
      const float t = frame / 30.0f;
      pose_scene(cubic, &cubic.clips[ci], t, {}, wa, a);
      pose_scene(sampled, &sampled.clips[ci], t, {}, wb, b);
      const double d = test::max_pose_difference(a, b) / size;
      if (std::find(key_frames.begin(), key_frames.end(), frame) != key_frames.end()) {
        worst_key = std::max(worst_key, d);
      } else if (d > worst_between) {
        worst_between = d;
        worst_frame = frame;
      }
    }
    std::printf(
        "[ measured ] blender_arm %s, cubic vs sampled (of the model size %.3g): at key frames %.2g, "
        "between keys %.2g (frame %d)\n",
        cubic.clips[ci].name.c_str(), size, worst_key, worst_between, worst_frame);
    EXPECT_LT(worst_key, 1e-5) << cubic.clips[ci].name;
    EXPECT_LT(worst_between, 1e-3) << cubic.clips[ci].name << " frame " << worst_frame;
  }
}

TEST(BlenderArm, BetweenFramesTheCubicCurveIsSmoothNotTheLinearBake) {
  // Half-way between frames the two files legitimately differ (LINEAR chords vs the curve), but
  // only by a little: a sanity bound on the spline, and evidence that both are really sampled.
  const Scene cubic = load_gltf(gltf_asset("blender/blender_arm_cubic.glb"));
  const Scene sampled = load_gltf(gltf_asset("blender/blender_arm_sampled.glb"));
  const double size = test::bbox_diagonal(test::rest_pose(sampled));
  PoseWorkspace wa, wb;
  PosedScene a, b;
  double worst = 0;
  for (int frame = 1; frame < 61; ++frame) {
    // The STEP translation jumps at frames 9, 25, 40 and 61; the LINEAR bake spreads each jump
    // over the frame before it, so those intervals differ by the jump.
    if (frame + 1 == 9 || frame + 1 == 25 || frame + 1 == 40 || frame + 1 == 61) continue;
    const float t = (frame + 0.5f) / 30.0f;
    pose_scene(cubic, &cubic.clips[0], t, {}, wa, a);
    pose_scene(sampled, &sampled.clips[0], t, {}, wb, b);
    worst = std::max(worst, test::max_pose_difference(a, b));
  }
  std::printf("[ measured ] blender_arm Reach: cubic vs sampled half-way between frames: %.3g of the model size\n",
              worst / size);
  EXPECT_LT(worst / size, 1e-2);
}

}  // namespace
}  // namespace animkit
