#include "animkit/scene/cage_rig.h"

#include <algorithm>

#include "animkit/core/error.h"
#include "animkit/deform/vertex_normals.h"
#include "animkit/scene/pose.h"

namespace animkit {

int cage_binding_of(const Scene& scene, int node) {
  for (size_t i = 0; i < scene.cages.size(); ++i)
    if (scene.cages[i].node == node) return static_cast<int>(i);
  return -1;
}

bool is_cage_node(const Scene& scene, int node) {
  return std::any_of(scene.cages.begin(), scene.cages.end(), [&](const CageBinding& b) { return b.cage_node == node; });
}

static std::string where_of(int node) { return "nodes[" + std::to_string(node) + "].extras.animkit_cage"; }

// The structural checks, before anything is posed: indices in range, a cage that is one
// triangle primitive, a bound mesh that nothing else deforms.
static void check_binding(const Scene& s, const CageBinding& b) {
  const int n = static_cast<int>(s.nodes.size());
  if (b.node < 0 || b.node >= n)
    throw InputError(s.source, "extras.animkit_cage", "bound node " + std::to_string(b.node) + " out of range");
  const std::string where = where_of(b.node);
  const Node& node = s.nodes[b.node];
  if (node.mesh < 0) throw InputError(s.source, where, "the node has no mesh to deform");
  if (b.cage_node < 0 || b.cage_node >= n)
    throw InputError(s.source, where + ".cage", "node index " + std::to_string(b.cage_node) + " out of range");
  if (b.cage_node == b.node) throw InputError(s.source, where + ".cage", "a mesh cannot be its own cage");
  if (node.skin >= 0)
    throw InputError(s.source, where, "a cage-deformed mesh cannot also be skinned (skin the cage instead)");
  const Mesh& mesh = s.meshes[node.mesh];
  if (mesh.target_count())
    throw InputError(s.source, where, "a cage-deformed mesh cannot have morph targets (put them on the cage)");
  const Node& cn = s.nodes[b.cage_node];
  if (cn.mesh < 0) throw InputError(s.source, where + ".cage", "node " + std::to_string(b.cage_node) + " has no mesh");
  const Mesh& cage = s.meshes[cn.mesh];
  if (cage.primitives.size() != 1)
    throw InputError(s.source, "meshes[" + std::to_string(cn.mesh) + "]",
                     "a cage must be one triangle primitive, this mesh has " + std::to_string(cage.primitives.size()));
  if (cage.primitives[0].indices.empty())
    throw InputError(s.source, "meshes[" + std::to_string(cn.mesh) + "].primitives[0]",
                     "a cage must be a triangle list");
  if (cage_binding_of(s, b.cage_node) >= 0)
    throw InputError(s.source, where + ".cage",
                     "node " + std::to_string(b.cage_node) + " is itself cage-deformed (cages do not nest)");
}

void bind_cages(Scene& scene, int threads) {
  if (scene.cages.empty()) return;
  std::vector<int> seen;
  for (const CageBinding& b : scene.cages) {
    check_binding(scene, b);
    if (std::find(seen.begin(), seen.end(), b.node) != seen.end())
      throw InputError(scene.source, where_of(b.node), "the node is bound to two cages");
    seen.push_back(b.node);
  }
  // The rest pose gives the rest cage (after its default morph weights and skin) and the bound
  // meshes' rest world positions.
  // Posed without its bindings, each bound mesh is simply placed by its node's transform.
  PoseWorkspace ws;
  PosedScene rest;
  {
    std::vector<CageBinding> bindings = std::move(scene.cages);
    scene.cages.clear();
    try {
      pose_scene(scene, nullptr, 0.0f, {}, ws, rest);
    } catch (...) {
      scene.cages = std::move(bindings);
      throw;
    }
    scene.cages = std::move(bindings);
  }
  auto posed_mesh = [&](int node) -> const PosedMesh& {
    for (const PosedMesh& pm : rest.meshes)
      if (pm.node == node) return pm;
    throw InputError(scene.source, where_of(node), "node has no posed mesh");  // unreachable: checked above
  };
  for (CageBinding& b : scene.cages) {
    auto bound = std::make_shared<BoundCage>();
    const std::string where = where_of(b.node);
    const Primitive& cp = scene.meshes[scene.nodes[b.cage_node].mesh].primitives[0];
    bound->rest_cage = posed_mesh(b.cage_node).primitives[0].positions.cast<double>();
    bound->faces.resize(static_cast<Eigen::Index>(cp.indices.size() / 3), 3);
    for (size_t k = 0; k < cp.indices.size(); ++k) bound->faces.data()[k] = static_cast<int>(cp.indices[k]);
    const std::string cage_name = scene.source + " (" + where + ".cage: node " + std::to_string(b.cage_node) + ")";
    validate_cage(bound->rest_cage, bound->faces, cage_name);
    const Mesh& mesh = scene.meshes[scene.nodes[b.node].mesh];
    const PosedMesh& pm = posed_mesh(b.node);
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      const CagePoints points = pm.primitives[p].positions.cast<double>();
      const std::string mesh_name =
          scene.source + " (nodes[" + std::to_string(b.node) + "] primitive " + std::to_string(p) + ")";
      bound->primitives.push_back(
          to_float(compute_cage_weights(bound->rest_cage, bound->faces, points, b.method, threads, mesh_name)));
    }
    b.bound = std::move(bound);
  }
}

Scene make_cage_rig(const Points& mesh_positions, const std::vector<uint32_t>& mesh_triangles, const CagePoints& cage,
                    const CageFaces& faces, CageMethod method, const std::vector<float>& key_times,
                    const std::vector<CagePoints>& key_cages, const std::string& clip_name, int threads) {
  if (key_times.size() != key_cages.size()) throw InputError("", "cage keys", "one time per key cage is needed");
  Scene s;
  s.source = "cage rig";
  s.format = "animkit cage rig";
  s.nodes.resize(2);
  s.nodes[0].name = "mesh";
  s.nodes[0].mesh = 0;
  s.nodes[1].name = "cage";
  s.nodes[1].mesh = 1;
  s.meshes.resize(2);
  s.meshes[0].name = "mesh";
  Primitive& mp = s.meshes[0].primitives.emplace_back();
  mp.positions = mesh_positions;
  mp.indices = mesh_triangles;
  if (!mesh_triangles.empty()) vertex_normals(mesh_positions, mesh_triangles, mp.normals);

  s.meshes[1].name = "cage";
  Primitive& cp = s.meshes[1].primitives.emplace_back();
  cp.positions = cage.cast<float>();
  cp.indices.assign(faces.data(), faces.data() + faces.size());
  const int K = static_cast<int>(key_cages.size());
  for (int k = 0; k < K; ++k) {
    check_same_cage_topology(cage, faces, key_cages[k], CageFaces(), "cage key " + std::to_string(k));
    MorphTarget& t = cp.targets.emplace_back();
    t.name = "key" + std::to_string(k);
    const Points d = (key_cages[k] - cage).cast<float>();
    for (Eigen::Index v = 0; v < d.rows(); ++v)
      if (!d.row(v).isZero(0)) t.indices.push_back(static_cast<uint32_t>(v));
    t.position_deltas.resize(static_cast<Eigen::Index>(t.indices.size()), 3);
    for (size_t i = 0; i < t.indices.size(); ++i)
      t.position_deltas.row(static_cast<Eigen::Index>(i)) = d.row(t.indices[i]);
  }
  s.meshes[1].default_weights.assign(K, 0.0f);
  if (K > 0) {
    Clip& clip = s.clips.emplace_back();
    clip.name = clip_name;
    Track& tr = clip.tracks.emplace_back();
    tr.target = 1;  // joint index; equals the node index here (both nodes are roots, in order)
    tr.path = TrackPath::Weights;
    tr.interpolation = Interpolation::Linear;
    tr.width = K;
    tr.times = key_times;
    tr.values.assign(static_cast<size_t>(K) * K, 0.0f);
    for (int k = 0; k < K; ++k) tr.values[static_cast<size_t>(k) * K + k] = 1.0f;
    tr.validate("cage keys", "times");
  }
  s.cages.push_back({0, 1, method, nullptr});
  s.build_skeleton();
  // The track targets a skeleton joint: map node 1 to its joint explicitly.
  if (K > 0) s.clips[0].tracks[0].target = s.joint_of_node[1];
  bind_cages(s, threads);
  return s;
}

}  // namespace animkit
