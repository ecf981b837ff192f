#include "animkit/scene/pose.h"

#include "animkit/core/error.h"
#include "animkit/deform/blend_shapes.h"
#include "animkit/deform/vertex_normals.h"
#include "animkit/scene/cage_rig.h"

namespace animkit {

std::vector<float> default_morph_weights(const Scene& scene, int node) {
  const Node& n = scene.nodes[node];
  if (n.mesh < 0) return {};
  const Mesh& m = scene.meshes[n.mesh];
  std::vector<float> w = !n.weights.empty() ? n.weights : m.default_weights;
  w.resize(m.target_count(), 0.0f);
  return w;
}

// Points a skinning job (any method) at a primitive's influences and the input/output arrays.
template <class Job>
static void bind_mesh(Job& job, const Primitive& prim, const Points& P, const Points& N, PosedPrimitive& pp) {
  job.influences = prim.influences.per_vertex;
  job.joints = prim.influences.joints;
  job.weights = prim.influences.weights;
  job.in_positions = {P.data(), static_cast<size_t>(P.size())};
  job.out_positions = {pp.positions.data(), static_cast<size_t>(pp.positions.size())};
  if (N.rows()) {
    job.in_normals = {N.data(), static_cast<size_t>(N.size())};
    job.out_normals = {pp.normals.data(), static_cast<size_t>(pp.normals.size())};
  }
}

static void normalize_rows(Points& p) {
  for (Eigen::Index r = 0; r < p.rows(); ++r) {
    const float len = p.row(r).norm();
    if (len > 0) p.row(r) /= len;
  }
}

// Second pass: every cage-bound mesh instance as W · controls of its posed cage.
static void pose_cage_bound_meshes(const Scene& scene, PoseWorkspace& ws, PosedScene& out) {
  for (const CageBinding& b : scene.cages) {
    if (!b.bound)
      throw std::logic_error("pose_scene: the cage bindings of " + scene.source +
                             " are not prepared (call bind_cages)");
    const PosedMesh* cage = nullptr;
    PosedMesh* target = nullptr;
    for (PosedMesh& pm : out.meshes) {
      if (pm.node == b.cage_node) cage = &pm;
      if (pm.node == b.node) target = &pm;
    }
    if (!cage || !target) continue;
    ws.posed_cage = cage->primitives.at(0).positions.cast<double>();
    cage_controls(b.method, b.bound->rest_cage, ws.posed_cage, b.bound->faces, ws.cage_controls);
    ws.cage_controls_f = ws.cage_controls.cast<float>();
    const Mesh& mesh = scene.meshes[target->mesh];
    target->primitives.resize(mesh.primitives.size());
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      PosedPrimitive& pp = target->primitives[p];
      deform_with_cage(b.bound->primitives.at(p), ws.cage_controls_f, pp.positions);
      if (mesh.primitives[p].normals.rows())
        vertex_normals(pp.positions, mesh.primitives[p].indices, pp.normals);
      else
        pp.normals.resize(0, 3);
    }
  }
}

void pose_scene(const Scene& scene, const Clip* clip, float t, const PoseOptions& options, PoseWorkspace& ws,
                PosedScene& out) {
  const Skeleton& sk = scene.skeleton;
  const int nj = sk.size();
  ws.locals.assign(sk.rest.begin(), sk.rest.end());
  ws.weights.resize(nj);
  for (auto& w : ws.weights) w.clear();
  if (clip) {
    if (ws.cursor_clip != clip) {
      ws.cursor.reset(*clip);
      ws.cursor_clip = clip;
    }
    sample_clip(*clip, t, options.extrapolation, ws.cursor, ws.locals, ws.weights);
  }
  ws.local_matrices.resize(nj);
  ws.joint_world.resize(nj);
  local_matrices(ws.locals, ws.local_matrices);
  // glTF nodes given by `matrix` keep it (the specification forbids animating them).
  for (int j = 0; j < nj; ++j) {
    const Node& n = scene.nodes[scene.node_of_joint[j]];
    if (n.matrix) ws.local_matrices[j] = *n.matrix;
  }
  local_to_model(sk.parents, ws.local_matrices, ws.joint_world);

  out.node_world.resize(scene.nodes.size());
  for (size_t i = 0; i < scene.nodes.size(); ++i) out.node_world[i] = ws.joint_world[scene.joint_of_node[i]];

  out.meshes.clear();
  if (!options.meshes) return;
  for (size_t ni = 0; ni < scene.nodes.size(); ++ni) {
    const Node& node = scene.nodes[ni];
    if (node.mesh < 0) continue;
    const Mesh& mesh = scene.meshes[node.mesh];
    PosedMesh& pm = out.meshes.emplace_back();
    pm.node = static_cast<int>(ni);
    pm.mesh = node.mesh;
    if (cage_binding_of(scene, static_cast<int>(ni)) >= 0) continue;  // after its cage, below
    const std::vector<float>& animated = ws.weights[scene.joint_of_node[ni]];
    const std::vector<float> weights = animated.empty() ? default_morph_weights(scene, static_cast<int>(ni)) : animated;

    const Skin* skin = node.skin >= 0 ? &scene.skins[node.skin] : nullptr;
    if (skin) {
      ws.palette.resize(skin->joints.size());
      for (size_t k = 0; k < skin->joints.size(); ++k)
        ws.palette[k] = SkinMatrix::from(out.node_world[skin->joints[k]] * skin->inverse_bind[k]);
      if (options.skinning == SkinningMethod::DualQuaternion) {
        ws.dq_palette.resize(ws.palette.size());
        ws.dq_stretch.resize(ws.palette.size());
        std::string why;
        if (!dual_quaternion_palette(ws.palette, ws.dq_palette, ws.dq_stretch, &ws.dq_non_rigid, &why))
          throw InputError(scene.source, "skins[" + std::to_string(node.skin) + "]", why);
      }
    }
    const Mat4& M = out.node_world[ni];
    const Eigen::Matrix3f normal_matrix = M.block<3, 3>(0, 0).inverse().transpose();

    for (const Primitive& prim : mesh.primitives) {
      PosedPrimitive& pp = pm.primitives.emplace_back();
      // 1. Morph targets (glTF: morph first, then skin).
      const bool morphed = !prim.targets.empty();
      if (morphed) {
        apply_blend_shapes(prim.positions, prim.targets, weights, ws.morphed_positions);
        if (prim.normals.rows()) apply_blend_shape_normals(prim.normals, prim.targets, weights, ws.morphed_normals);
      }
      const Points& P = morphed ? ws.morphed_positions : prim.positions;
      const Points& N = morphed && prim.normals.rows() ? ws.morphed_normals : prim.normals;
      pp.positions.resize(P.rows(), 3);
      pp.normals.resize(N.rows(), 3);
      // 2. Skinning (joint world · inverse bind; the mesh node's own transform does not apply),
      //    or the node's world transform for an unskinned mesh.
      if (skin && prim.influences.per_vertex > 0 && options.skinning == SkinningMethod::DualQuaternion) {
        DualQuatSkinningJob job;
        job.palette = ws.dq_palette;
        if (ws.dq_non_rigid) job.stretch = ws.dq_stretch;
        bind_mesh(job, prim, P, N, pp);
        job.run();
        normalize_rows(pp.normals);
      } else if (skin && prim.influences.per_vertex > 0) {
        SkinningJob job;
        job.method = options.skinning;
        job.palette = ws.palette;
        bind_mesh(job, prim, P, N, pp);
        job.run();
        normalize_rows(pp.normals);
      } else {
        for (Eigen::Index r = 0; r < P.rows(); ++r)
          pp.positions.row(r) = (M.block<3, 3>(0, 0) * P.row(r).transpose() + M.block<3, 1>(0, 3)).transpose();
        for (Eigen::Index r = 0; r < N.rows(); ++r)
          pp.normals.row(r) = (normal_matrix * N.row(r).transpose()).transpose();
        normalize_rows(pp.normals);
      }
    }
  }
  pose_cage_bound_meshes(scene, ws, out);
}

void require_finite_pose(const Scene& scene, const PosedScene& posed, float t) {
  auto fail = [&](const std::string& where, const char* what) {
    throw InputError(scene.source, where,
                     std::string(what) + " at t = " + std::to_string(t) +
                         " is not finite (the file's numbers overflow when combined)");
  };
  for (size_t i = 0; i < posed.node_world.size(); ++i)
    if (!posed.node_world[i].allFinite()) fail("nodes[" + std::to_string(i) + "]", "the world transform");
  for (const PosedMesh& m : posed.meshes)
    for (size_t p = 0; p < m.primitives.size(); ++p)
      if (!m.primitives[p].positions.allFinite() || !m.primitives[p].normals.allFinite())
        fail("meshes[" + std::to_string(m.mesh) + "].primitives[" + std::to_string(p) + "] (node " +
                 std::to_string(m.node) + ")",
             "the posed geometry");
}

RestBounds rest_bounds(const Scene& scene, bool meshes) {
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions po;
  po.meshes = meshes;
  pose_scene(scene, nullptr, 0.0f, po, ws, posed);
  RestBounds out;
  for (const PosedMesh& m : posed.meshes)
    for (const PosedPrimitive& p : m.primitives)
      for (Eigen::Index v = 0; v < p.positions.rows(); ++v)
        if (p.positions.row(v).allFinite()) out.box.extend(p.positions.row(v).transpose());
  out.of_meshes = !out.box.isEmpty();
  if (!out.of_meshes)
    for (const Mat4& w : posed.node_world)
      if (w.allFinite()) out.box.extend(Vec3(w.block<3, 1>(0, 3)));
  return out;
}

}  // namespace animkit
