#include "animkit/scene/edit.h"

#include <algorithm>

namespace animkit {

void scale_scene(Scene& scene, float s) {
  for (Node& n : scene.nodes) {
    n.local.translation *= s;
    if (n.matrix) n.matrix->block<3, 1>(0, 3) *= s;
  }
  for (Transform& t : scene.skeleton.rest) t.translation *= s;
  for (Clip& c : scene.clips)
    for (Track& t : c.tracks)
      if (t.path == TrackPath::Translation)
        for (float& v : t.values) v *= s;  // values and tangents are both lengths
  for (Mesh& m : scene.meshes)
    for (Primitive& p : m.primitives) {
      p.positions *= s;
      for (MorphTarget& t : p.targets) t.position_deltas *= s;
    }
  for (Skin& k : scene.skins)
    for (Mat4& ibm : k.inverse_bind) ibm.block<3, 1>(0, 3) *= s;
}

Quat z_up_to_y_up() { return Quat(Eigen::AngleAxisf(-static_cast<float>(EIGEN_PI) / 2, Vec3::UnitX())); }

void rotate_scene(Scene& scene, const Quat& r) {
  const Mat4 R = Transform{Vec3::Zero(), r, Vec3::Ones()}.matrix();
  for (Node& n : scene.nodes) {
    if (n.parent >= 0) continue;
    if (n.matrix) {
      *n.matrix = R * *n.matrix;
      n.local = Transform::from_matrix(*n.matrix);
    } else {
      n.local.translation = r * n.local.translation;
      n.local.rotation = (r * n.local.rotation).normalized();
    }
  }
  for (int j = 0; j < scene.skeleton.size(); ++j)
    if (scene.skeleton.parents[j] < 0) scene.skeleton.rest[j] = scene.nodes[scene.node_of_joint[j]].local;
  for (Clip& c : scene.clips)
    for (Track& t : c.tracks) {
      if (scene.skeleton.parents[t.target] >= 0) continue;
      const size_t elems = t.values.size() / t.width;
      for (size_t e = 0; e < elems; ++e) {
        float* v = &t.values[e * t.width];
        if (t.path == TrackPath::Translation) {
          const Vec3 x = r * Vec3(v[0], v[1], v[2]);
          v[0] = x.x();
          v[1] = x.y();
          v[2] = x.z();
        } else if (t.path == TrackPath::Rotation) {
          // Left-multiplying by r is linear in q, so it applies to CUBICSPLINE tangents as well.
          const Quat q = r * Quat(v[3], v[0], v[1], v[2]);
          v[0] = q.x();
          v[1] = q.y();
          v[2] = q.z();
          v[3] = q.w();
        }
      }
    }
  // Skinned meshes need nothing more: world'(joint) = R·world(joint), so with the inverse bind
  // matrices unchanged every skinned vertex becomes R·p, which is the rotated scene.
}

std::vector<int> joints_outside_skins(const Scene& scene) {
  if (scene.skins.empty()) return {};
  std::vector<char> used(scene.nodes.size(), 0);
  for (const Skin& skin : scene.skins)
    for (int node : skin.joints)
      if (node >= 0 && static_cast<size_t>(node) < used.size()) used[node] = 1;
  std::vector<int> out;
  for (int j = 0; j < scene.skeleton.size(); ++j)
    if (!used[scene.node_of_joint[j]]) out.push_back(j);
  return out;
}

std::vector<int> skin_root_joints(const Scene& scene) {
  std::vector<char> used(scene.nodes.size(), 0);
  for (const Skin& skin : scene.skins)
    for (int node : skin.joints)
      if (node >= 0 && static_cast<size_t>(node) < used.size()) used[node] = 1;
  std::vector<int> out;
  for (int j = 0; j < scene.skeleton.size(); ++j) {
    const int node = scene.node_of_joint[j], parent = scene.nodes[node].parent;
    if (used[node] && (parent < 0 || !used[parent])) out.push_back(j);
  }
  return out;
}

std::vector<int> held_joints(const Scene& scene, bool move_helpers, bool move_root) {
  std::vector<int> out;
  if (!move_helpers) out = joints_outside_skins(scene);
  if (!move_root)
    for (int j : skin_root_joints(scene)) out.push_back(j);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<Transform> bind_pose(const Scene& scene) {
  const Skeleton& sk = scene.skeleton;
  std::vector<const Mat4*> ibm(scene.nodes.size(), nullptr);
  for (const Skin& skin : scene.skins)
    for (size_t k = 0; k < skin.joints.size() && k < skin.inverse_bind.size(); ++k)
      if (skin.joints[k] >= 0 && static_cast<size_t>(skin.joints[k]) < ibm.size() && !ibm[skin.joints[k]])
        ibm[skin.joints[k]] = &skin.inverse_bind[k];
  std::vector<Mat4> world(sk.size());
  std::vector<Transform> locals(sk.rest);
  for (int j = 0; j < sk.size(); ++j) {
    const int p = sk.parents[j];
    const Mat4* bound = ibm[scene.node_of_joint[j]];
    if (!bound) {
      world[j] = p < 0 ? sk.rest[j].matrix() : Mat4(world[p] * sk.rest[j].matrix());
      continue;
    }
    world[j] = bound->inverse();
    locals[j] = Transform::from_matrix(p < 0 ? world[j] : Mat4(world[p].inverse() * world[j]));
  }
  return locals;
}

std::vector<Transform> sample_skeleton_pose(const Scene& scene, const Clip* clip, float t) {
  std::vector<Transform> locals = scene.skeleton.rest;
  if (clip) {
    SamplingCursor cursor;
    std::vector<std::vector<float>> weights(scene.skeleton.size());
    sample_clip(*clip, t, Extrapolation::Clamp, cursor, locals, weights);
  }
  return locals;
}

Scene scene_with_pose(const Scene& scene, std::span<const Transform> locals, const Clip* source_clip,
                      const std::string& clip_name) {
  Scene s = scene;
  for (int j = 0; j < s.skeleton.size(); ++j) {
    Node& n = s.nodes[s.node_of_joint[j]];
    const Transform& was = scene.skeleton.rest[j];
    const bool moved = locals[j].translation != was.translation ||
                       locals[j].rotation.coeffs() != was.rotation.coeffs() || locals[j].scale != was.scale;
    if (!moved) continue;  // a node that kept its pose keeps its form (a glTF matrix stays one)
    n.local = locals[j];
    n.matrix.reset();
  }
  s.build_skeleton();
  Clip clip;
  clip.name = clip_name;
  clip.sample_period = source_clip && source_clip->sample_period > 0 ? source_clip->sample_period : 1.0 / 30;
  std::vector<char> moves(s.skeleton.size(), 0);
  if (source_clip)
    for (const Track& t : source_clip->tracks)
      if (t.path == TrackPath::Translation && t.target >= 0 && t.target < s.skeleton.size()) moves[t.target] = 1;
  for (int j = 0; j < s.skeleton.size(); ++j) {
    const Node& node = s.nodes[s.node_of_joint[j]];
    if (node.matrix) continue;  // kept as a matrix: glTF animates no such node
    if (node.mesh >= 0 && node.skin >= 0) continue;  // a skinned mesh ignores its node's transform
    Track r;
    r.target = j;
    r.path = TrackPath::Rotation;
    r.width = 4;
    r.times = {0.0f};
    const Quat& q = locals[j].rotation;
    r.values = {q.x(), q.y(), q.z(), q.w()};
    clip.tracks.push_back(std::move(r));
    if (s.skeleton.parents[j] < 0 || moves[j]) {
      Track t;
      t.target = j;
      t.path = TrackPath::Translation;
      t.width = 3;
      t.times = {0.0f};
      t.values = {locals[j].translation.x(), locals[j].translation.y(), locals[j].translation.z()};
      clip.tracks.push_back(std::move(t));
    }
  }
  s.clips.push_back(std::move(clip));
  return s;
}

}  // namespace animkit
