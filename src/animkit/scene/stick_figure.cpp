// add_stick_figure (stick_figure.h).
#include "animkit/scene/stick_figure.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "animkit/skeleton/skeleton.h"

namespace animkit {

bool add_stick_figure(Scene& scene) {
  const Skeleton& sk = scene.skeleton;
  const int nj = sk.size();
  const std::vector<Mat4> world = rest_model_matrices(sk);
  auto position = [&](int j) -> Vec3 { return world[j].block<3, 1>(0, 3); };

  // Bones: (parent, child) with a length; the figure's width follows the skeleton's own scale.
  float longest = 0;
  for (int j = 0; j < nj; ++j)
    if (sk.parents[j] >= 0) {
      const float len = (position(j) - position(sk.parents[j])).norm();
      if (std::isfinite(len)) longest = std::max(longest, len);
    }
  // Bones shorter than a thousandth of the longest would not show (and their faces would be
  // too small for float normals): they are left out.
  std::vector<std::array<int, 2>> bones;
  for (int j = 0; j < nj; ++j) {
    const int p = sk.parents[j];
    if (p < 0) continue;
    const float len = (position(j) - position(p)).norm();
    if (std::isfinite(len) && len > 1e-3f * longest) bones.push_back({p, j});
  }
  if (bones.empty()) return false;

  // The skin lists the joints that have children (each bone turns with its parent): leaves such
  // as a BVH's End Sites are no joints of it, so that they stay End Sites when written back.
  std::vector<int> skin_index(nj, -1), skin_joints;
  for (int j = 0; j < nj; ++j)
    if (sk.parents[j] >= 0 && skin_index[sk.parents[j]] < 0) skin_index[sk.parents[j]] = 0;
  for (int j = 0; j < nj; ++j)
    if (skin_index[j] == 0) {
      skin_index[j] = static_cast<int>(skin_joints.size());
      skin_joints.push_back(j);
    }

  Primitive prim;
  prim.positions.resize(static_cast<Eigen::Index>(bones.size() * 24), 3);
  prim.normals.resize(prim.positions.rows(), 3);
  prim.influences.per_vertex = 4;
  prim.influences.joints.assign(bones.size() * 24 * 4, 0);
  prim.influences.weights.assign(bones.size() * 24 * 4, 0.0f);
  Eigen::Index v = 0;
  for (const auto& [p, c] : bones) {
    const Vec3 a = position(p), b = position(c), axis = (b - a).normalized();
    const float len = (b - a).norm();
    // Two directions across the bone, from the world axis least aligned with it.
    Eigen::Index least = 0;
    axis.cwiseAbs().minCoeff(&least);
    const Vec3 ref = Vec3::Unit(least);
    const Vec3 u = axis.cross(ref).normalized(), w = axis.cross(u);
    const float r = std::min(0.1f * len, 0.05f * longest);
    const Vec3 mid = a + 0.1f * len * axis;
    const std::array<Vec3, 4> ring = {mid + r * u, mid + r * w, mid - r * u, mid - r * w};
    for (int k = 0; k < 4; ++k) {
      const Vec3& q0 = ring[k];
      const Vec3& q1 = ring[(k + 1) % 4];
      // Two faces per side, wound counter-clockwise seen from outside; flat normals.
      for (const std::array<Vec3, 3>& tri : {std::array<Vec3, 3>{a, q1, q0}, std::array<Vec3, 3>{b, q0, q1}}) {
        // The face normal from the bone's own frame (exact, whatever the coordinates' size).
        const Vec3 n = (tri[1] - tri[0]).cast<double>().cross((tri[2] - tri[0]).cast<double>()).normalized().cast<float>();
        for (const Vec3& x : tri) {
          prim.positions.row(v) = x.transpose();
          prim.normals.row(v) = n.transpose();
          prim.influences.joints[v * 4] = static_cast<uint16_t>(skin_index[p]);
          prim.influences.weights[v * 4] = 1.0f;
          prim.indices.push_back(static_cast<uint32_t>(v));
          ++v;
        }
      }
    }
  }
  prim.material = static_cast<int>(scene.materials.size());
  Material bone_material;
  bone_material.name = "animkit_bones";
  bone_material.base_color = Eigen::Vector4f(0.85f, 0.72f, 0.45f, 1.0f);
  bone_material.metallic = 0;
  bone_material.roughness = 0.6f;
  scene.materials.push_back(bone_material);

  Mesh mesh;
  mesh.name = "stick_figure";
  mesh.primitives.push_back(std::move(prim));
  scene.meshes.push_back(std::move(mesh));
  Skin skin;
  skin.name = "stick_figure";
  for (int j : skin_joints) {
    skin.joints.push_back(scene.node_of_joint[j]);
    skin.inverse_bind.push_back(world[j].inverse());
  }
  scene.skins.push_back(std::move(skin));

  // The holder is a new root; joints are renumbered by build_skeleton(), so clips are mapped
  // through their nodes.
  const std::vector<int> node_of_joint = scene.node_of_joint;
  Node holder;
  holder.name = "stick_figure";
  holder.mesh = static_cast<int>(scene.meshes.size()) - 1;
  holder.skin = static_cast<int>(scene.skins.size()) - 1;
  scene.nodes.push_back(holder);
  scene.build_skeleton();
  for (Clip& clip : scene.clips)
    for (Track& t : clip.tracks) t.target = scene.joint_of_node[node_of_joint[t.target]];
  return true;
}

}  // namespace animkit
