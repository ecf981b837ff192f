#pragma once
// The posing pipeline: sample a clip → local transforms → FK → morph → skin, for every node
// and mesh instance of a scene. Scene is the static model, PoseWorkspace the reusable buffers
// (Pinocchio's Model/Data split); pose_scene() allocates nothing once the workspace is warm.
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/deform/cage_mesh.h"
#include "animkit/deform/dual_quaternion_skinning.h"
#include "animkit/deform/skinning.h"
#include "animkit/scene/scene.h"

namespace animkit {

struct PosedPrimitive {
  Points positions;  ///< world space
  Points normals;    ///< world space, unit length; empty if the primitive has none
};

struct PosedMesh {
  int node = -1;
  int mesh = -1;
  std::vector<PosedPrimitive> primitives;
};

struct PosedScene {
  std::vector<Mat4> node_world;   ///< per node, file order
  std::vector<PosedMesh> meshes;  ///< mesh instances, node order
};

struct PoseWorkspace {
  SamplingCursor cursor;
  const Clip* cursor_clip = nullptr;
  std::vector<Transform> locals;
  std::vector<std::vector<float>> weights;  ///< animated morph weights per joint
  std::vector<Mat4> local_matrices, joint_world;
  std::vector<SkinMatrix> palette;
  std::vector<DualQuat> dq_palette;       ///< SkinningMethod::DualQuaternion
  std::vector<StretchMatrix> dq_stretch;  ///< its non-rigid parts (used when dq_non_rigid)
  bool dq_non_rigid = false;
  Points morphed_positions, morphed_normals;
  CagePoints posed_cage, cage_controls;  ///< cage rigs (Scene::cages)
  Points cage_controls_f;
};

struct PoseOptions {
  Extrapolation extrapolation = Extrapolation::Clamp;
  SkinningMethod skinning = SkinningMethod::Linear;
  bool meshes = true;  ///< false: node transforms only
};

/// Poses `scene` at time t of `clip` (nullptr: the rest pose). Cage-deformed meshes
/// (Scene::cages, prepared by bind_cages()) follow their posed cages; their normals, if the
/// primitive has normals, are recomputed from the deformed triangles.
void pose_scene(const Scene& scene, const Clip* clip, float t, const PoseOptions& options, PoseWorkspace& ws,
                PosedScene& out);

/// Throws InputError naming the scene's file and the first node or mesh primitive whose posed
/// numbers are not finite (values that are finite in the file can overflow when multiplied
/// down a hierarchy): a verb checks before it writes, so exit 0 means finite output.
void require_finite_pose(const Scene& scene, const PosedScene& posed, float t);

/// Morph weights that apply to a node's mesh when nothing animates them: node.weights, else
/// mesh.weights, else zeros.
std::vector<float> default_morph_weights(const Scene& scene, int node);

/// The box the rest pose fills: its posed meshes' vertices (skinned as bound), or its nodes'
/// origins when it has no meshes or `meshes` is false (cage rigs whose coordinates were not
/// computed). Non-finite points are left out; empty when nothing is finite.
struct RestBounds {
  Eigen::AlignedBox3f box;
  bool of_meshes = false;
};
RestBounds rest_bounds(const Scene& scene, bool meshes = true);

}  // namespace animkit
