#pragma once
// The in-memory scene every reader produces and every writer consumes: a node hierarchy (its
// skeleton), meshes with morph targets and skin influences, skins and clips. It mirrors glTF's
// model, so glTF round-trips, and BVH/other readers fill the parts they have.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/core/transform.h"
#include "animkit/deform/mesh_data.h"
#include "animkit/scene/node_constraints.h"
#include "animkit/scene/spring_bones.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit {

enum class AlphaMode { Opaque, Mask, Blend };

/// What animkit needs of a glTF material to draw it (everything else a material holds stays in
/// the file's own JSON and is written back as it was: see GltfSource).
struct Material {
  std::string name;
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();  ///< pbrMetallicRoughness.baseColorFactor (linear RGBA)
  int base_color_texture = -1;  ///< index into Scene::textures (sRGB), multiplied with base_color, or -1
  int base_color_texcoord = 0;  ///< which TEXCOORD_n it reads (animkit reads TEXCOORD_0)
  float metallic = 1, roughness = 1;
  bool double_sided = false;
  AlphaMode alpha_mode = AlphaMode::Opaque;
  float alpha_cutoff = 0.5f;  ///< AlphaMode::Mask: fragments with less alpha are not drawn
};

/// A glTF texture: an image and how it is sampled (glTF's sampler enums; -1 = not given).
struct Texture {
  int image = -1;  ///< index into Scene::images
  int wrap_s = 10497, wrap_t = 10497;  ///< REPEAT unless the sampler says otherwise
  int mag_filter = -1, min_filter = -1;
};

/// An image as the file stores it (PNG, JPEG, ...): its bytes are read only when something needs
/// them (a render), by `bytes()`, which throws InputError naming the image.
struct ImageSource {
  std::string name, mime_type;
  std::function<std::vector<unsigned char>()> bytes;
};

struct Primitive {
  int material = -1;              ///< index into Scene::materials, or -1 (glTF's default material)
  Points positions;               ///< bind-pose positions
  Points normals;                 ///< same rows as positions, or empty
  std::vector<uint32_t> indices;  ///< triangle list (3 per triangle); empty if not triangles
  Influences influences;          ///< empty for an unskinned primitive
  std::vector<MorphTarget> targets;
  std::vector<float> texcoords;   ///< TEXCOORD_0, vertex_count × 2, or empty
  std::vector<float> colors;      ///< COLOR_0 as linear RGBA, vertex_count × 4, or empty

  size_t vertex_count() const { return static_cast<size_t>(positions.rows()); }
  size_t triangle_count() const { return indices.size() / 3; }
};

struct Mesh {
  std::string name;
  std::vector<Primitive> primitives;
  std::vector<float> default_weights;  ///< mesh.weights (morph weights), or zeros
  size_t target_count() const { return primitives.empty() ? 0 : primitives[0].targets.size(); }
};

struct Skin {
  std::string name;
  std::vector<int> joints;         ///< node indices
  std::vector<Mat4> inverse_bind;  ///< one per joint
  int skeleton = -1;               ///< node index of the skeleton root, if given
};

struct Node {
  std::string name;
  int parent = -1;             ///< node index, -1 for a root
  Transform local;             ///< rest TRS (decomposed from `matrix` when that is given)
  std::optional<Mat4> matrix;  ///< glTF `matrix`: used as is (such nodes are never animated)
  int mesh = -1;
  int skin = -1;
  std::vector<float> weights;  ///< node's morph weights override, or empty
  /// A BVH joint's CHANNELS as the file listed them ("Xposition Yposition Zposition Zrotation
  /// Xrotation Yrotation"), so that BVH → glTF → BVH restores them; kept in glTF as the node
  /// extras {"animkit_bvh_channels": ...}. Empty for other nodes.
  std::string bvh_channels;
};

enum class CageMethod;
struct BoundCage;  // scene/cage_rig.h: the coordinates, computed once by bind_cages()

/// A mesh instance deformed by a cage: every vertex of `node`'s mesh follows the posed cage
/// (the world-space mesh of `cage_node`, itself animated by anything glTF animates: morph
/// weights for keyframed cage positions, skinning, node transforms). Stored in glTF as the
/// node extras {"animkit_cage": {"cage": cage_node, "method": "mvc"|"green"}}.
struct GltfSource;  // io/gltf_source.h: the glTF a scene was read from, for lossless writing

struct CageBinding {
  int node = -1;
  int cage_node = -1;
  CageMethod method{};
  std::shared_ptr<const BoundCage> bound;  ///< set by bind_cages(); shared between copies
};

struct Scene {
  std::string source;       ///< the file it came from
  std::string format;       ///< e.g. "glTF 2.0 binary (.glb)"
  std::vector<Node> nodes;  ///< in the file's order
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<ImageSource> images;
  std::vector<Skin> skins;
  std::vector<Clip> clips;         ///< track targets are skeleton joint indices (see below)
  std::vector<CageBinding> cages;  ///< cage-deformed mesh instances
  SpringBones springs;             ///< VRMC_springBone: node indices (procedural/spring_bone.h runs them)
  std::vector<NodeConstraint> constraints;  ///< VRMC_node_constraint, in node order (procedural/node_constraint.h)
  /// A VRM's humanoid (VRMC_vrm 1.0's humanoid.humanBones, or VRM 0.x's): VRM bone name → node,
  /// in the file's order; retargeting's "vrm" preset.
  std::vector<std::pair<std::string, int>> humanoid;
  /// Set by the glTF reader: what save_gltf() needs to write back everything the file held
  /// (materials, textures, cameras, extras, ...) beside what animkit changed. Shared by copies.
  std::shared_ptr<const GltfSource> gltf_source;

  /// The node hierarchy ordered parent-before-child, for FK. Built by build_skeleton().
  Skeleton skeleton;
  std::vector<int> joint_of_node;  ///< node index → skeleton joint
  std::vector<int> node_of_joint;  ///< skeleton joint → node index

  /// (Re)builds skeleton and the index maps from `nodes`. Throws InputError on a cycle.
  void build_skeleton();
  /// A clip by exact name, or by decimal index; throws InputError listing the clips otherwise.
  int find_clip(const std::string& name_or_index) const;
};

}  // namespace animkit
