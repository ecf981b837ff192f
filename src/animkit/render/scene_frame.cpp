#include "animkit/render/scene_frame.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/scene/cage_rig.h"

namespace animkit::render {

std::vector<int> skeleton_nodes(const Scene& scene) {
  std::vector<int> nodes;
  for (const Skin& s : scene.skins) nodes.insert(nodes.end(), s.joints.begin(), s.joints.end());
  if (scene.skins.empty())
    for (int i = 0; i < static_cast<int>(scene.nodes.size()); ++i)
      if (scene.nodes[i].mesh < 0) nodes.push_back(i);  // mesh holders are not bones
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  nodes.erase(std::remove_if(nodes.begin(), nodes.end(), [&](int n) { return n < 0 || n >= int(scene.nodes.size()); }),
              nodes.end());
  return nodes;
}

FrameContent scene_frame(const Scene& scene, const PosedScene& posed, const SceneDrawOptions& options,
                         TextureCache* textures) {
  FrameContent f;
  if (options.meshes)
    for (const PosedMesh& pm : posed.meshes) {
      if (pm.mesh < 0 || pm.mesh >= int(scene.meshes.size())) continue;
      const bool cage = is_cage_node(scene, pm.node);
      if (cage && !options.cages) continue;
      const Mesh& mesh = scene.meshes[pm.mesh];
      for (size_t p = 0; p < pm.primitives.size() && p < mesh.primitives.size(); ++p) {
        const PosedPrimitive& pp = pm.primitives[p];
        const Primitive& prim = mesh.primitives[p];
        if (prim.indices.empty() || pp.positions.rows() == 0) continue;
        MeshView v;
        v.positions = {pp.positions.data(), static_cast<size_t>(pp.positions.size())};
        if (pp.normals.rows() == pp.positions.rows())
          v.normals = {pp.normals.data(), static_cast<size_t>(pp.normals.size())};
        v.indices = prim.indices;
        v.edges_only = cage;
        if (prim.material >= 0 && static_cast<size_t>(prim.material) < scene.materials.size()) {
          v.material = &scene.materials[prim.material];
          if (prim.colors.size() == 4 * prim.vertex_count()) v.colors = prim.colors;
          // animkit reads TEXCOORD_0 alone: a texture on another set is drawn as its factor.
          if (textures && v.material->base_color_texture >= 0 && v.material->base_color_texcoord == 0 &&
              prim.texcoords.size() == 2 * prim.vertex_count()) {
            v.texture = textures->get(v.material->base_color_texture);
            if (v.texture) v.texcoords = prim.texcoords;
          }
        }
        f.meshes.push_back(v);
      }
    }
  const bool draw_skeleton = options.skeleton || f.meshes.empty();
  if (draw_skeleton && posed.node_world.size() == scene.nodes.size()) {
    const std::vector<int> nodes = skeleton_nodes(scene);
    std::vector<bool> in(scene.nodes.size(), false);
    for (int n : nodes) in[n] = true;
    auto origin = [&](int n) { return Vec3(posed.node_world[n].block<3, 1>(0, 3)); };
    for (int n : nodes) {
      f.joints.push_back(origin(n));
      int p = scene.nodes[n].parent;
      while (p >= 0 && !in[p]) p = scene.nodes[p].parent;
      if (p >= 0) f.bones.push_back({origin(p), origin(n)});
    }
  }
  return f;
}

Bounds3 animation_bounds(const Scene& scene, const Clip* clip, std::span<const float> times, const PoseOptions& pose,
                         const SceneDrawOptions& options, int follow) {
  Bounds3 box;
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions po = pose;
  po.meshes = options.meshes;
  for (float t : times) {
    pose_scene(scene, clip, t, po, ws, posed);
    const FrameContent f = scene_frame(scene, posed, options);
    Vec3 anchor = Vec3::Zero();
    if (follow >= 0 && static_cast<size_t>(follow) < posed.node_world.size())
      anchor = Vec3(posed.node_world[follow](0, 3), 0, posed.node_world[follow](2, 3));
    for (const MeshView& m : f.meshes)
      for (size_t i = 0; i + 2 < m.positions.size(); i += 3)
        box.add(Vec3(Vec3(m.positions[i], m.positions[i + 1], m.positions[i + 2]) - anchor));
    for (const Vec3& j : f.joints) box.add(Vec3(j - anchor));
  }
  return box;
}

int follow_node(const Scene& scene, const std::string& name) {
  if (name == "root") {
    const std::vector<int> nodes = skeleton_nodes(scene);
    std::vector<bool> in(scene.nodes.size(), false);
    for (int n : nodes) in[n] = true;
    for (int n : nodes)
      if (scene.nodes[n].parent < 0 || !in[scene.nodes[n].parent]) return n;
    throw InputError(scene.source, "--follow root", "the scene has no skeleton to follow");
  }
  std::vector<std::string> names;
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    if (scene.nodes[i].name == name) return static_cast<int>(i);
    names.push_back(scene.nodes[i].name);
  }
  throw InputError(scene.source, "--follow " + name, unknown_name_message("node", name, names));
}

std::vector<float> frame_times(double start, double duration, double fps, size_t max_frames) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw InputError("", "--fps", "must be a positive number of frames per second");
  if (!(duration >= 0) || !std::isfinite(duration))
    throw InputError("", "--duration", "must be a non-negative number of seconds");
  // Frames at start + k / fps for k·(1/fps) < duration; round so 1 s at 30 fps is 30 frames.
  const double exact = duration * fps;
  size_t n = static_cast<size_t>(std::ceil(exact - 1e-6));
  n = std::max<size_t>(n, 1);
  if (n > max_frames)
    throw InputError("", "--duration",
                     std::to_string(n) + " frames is more than the limit of " + std::to_string(max_frames));
  std::vector<float> t(n);
  for (size_t k = 0; k < n; ++k) t[k] = static_cast<float>(start + k / fps);
  return t;
}

std::string frame_caption(const std::string& clip, int frame, int frame_count, double time) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "frame %d/%d  t = %.3f s", frame, frame_count, time);
  return clip.empty() ? std::string(buf) : clip + "  " + buf;
}

}  // namespace animkit::render
