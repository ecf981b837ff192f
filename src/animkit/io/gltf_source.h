#pragma once
// What a Scene keeps of the glTF it was read from (private to io), so that writing it back is
// lossless: the JSON document exactly as read (materials, textures, cameras, lights, extras and
// extensions animkit does not interpret), every buffer's bytes, the files the images name, and
// the scene as read. save_gltf() writes each node, mesh, skin and animation that still equals
// what was read exactly as the source had it, and rewrites only what a verb changed.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

struct GltfSource {
  nlohmann::json json;                              ///< the document as read
  std::vector<std::vector<unsigned char>> buffers;  ///< buffers[i]'s bytes (GLB BIN chunk, file, data URI)
  std::vector<std::string> image_files;             ///< images[i]: the admitted file its uri names, or ""
  // The scene as read: a part still equal to its counterpart here is written as the source had it.
  std::vector<Node> nodes;
  std::vector<Mesh> meshes;
  std::vector<Skin> skins;
  std::vector<Clip> clips;
  SpringBones springs;  ///< as read: unchanged, the file's VRMC_springBone is written as it was
  std::vector<NodeConstraint> constraints;  ///< likewise VRMC_node_constraint
  size_t material_count = 0;  ///< materials animkit never changes: those past it are new
  std::vector<int> node_of_joint;  ///< track targets are joints: the mapping they meant
  /// clips[k].tracks[t] came from animations[k].channels[track_channels[k][t]] (the reader
  /// skips channels without target.node, which extensions use).
  std::vector<std::vector<size_t>> track_channels;
};

namespace detail {
/// The source of `scene`, just read from `json` and `buffers`.
std::shared_ptr<const GltfSource> make_gltf_source(const Scene& scene, nlohmann::json json,
                                                   std::vector<std::vector<unsigned char>> buffers,
                                                   std::vector<std::string> image_files);

/// Gives each of scene.images a reader of its bytes from the source (a bufferView, a data URI,
/// or the admitted file beside the glTF).
void attach_image_sources(Scene& scene);

// Exact equality of the scene's parts (bit for bit: a verb that changed nothing changed nothing).
bool same_points(const Points& a, const Points& b);
bool same_node(const Node& a, const Node& b);
bool same_primitive(const Primitive& a, const Primitive& b);
bool same_mesh(const Mesh& a, const Mesh& b);
bool same_skin(const Skin& a, const Skin& b);
/// Tracks target joints: `ja`/`jb` map each scene's joints to nodes.
bool same_track(const Track& a, const std::vector<int>& ja, const Track& b, const std::vector<int>& jb);
bool same_clip(const Clip& a, const std::vector<int>& ja, const Clip& b, const std::vector<int>& jb);
}  // namespace detail

}  // namespace animkit
