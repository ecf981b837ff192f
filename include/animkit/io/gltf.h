#pragma once
// glTF 2.0 in and out (.gltf with external or embedded buffers, and .glb), through tinygltf
// for the container and JSON; animkit decodes accessors itself, with every bound checked.
#include <string>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

/// How a glTF may reach beyond its own bytes.
struct GltfReadOptions {
  /// By default a buffer or image URI must name a file inside the folder that holds the glTF
  /// (after percent-decoding, "..", and symbolic links): anything else, and any URI scheme but
  /// data:, is an error naming buffers[i].uri / images[i].uri. True admits files anywhere (for
  /// trusted inputs); URI schemes other than data: stay refused (nothing is fetched).
  bool allow_external_uris = false;
};

/// Loads a glTF 2.0 file into a Scene. Every problem throws InputError naming the file and the
/// JSON path (e.g. "accessors[4]", "animations[0].samplers[2].input"). Skin weights that do not
/// sum to 1 are normalised (one warning per file); images are not decoded.
Scene load_gltf(const std::string& path, const GltfReadOptions& options = {});

/// The same from bytes in memory (`name` is used in messages; external URIs resolve against
/// `base_dir`). Used by the fuzzer.
Scene load_gltf_from_memory(const unsigned char* bytes, size_t size, const std::string& name,
                            const std::string& base_dir = "", const GltfReadOptions& options = {});

/// Writes a scene as glTF 2.0: binary .glb, or .gltf with the buffer embedded as a data URI,
/// chosen by the extension. Written to a temporary file and renamed.
void save_gltf(const Scene& scene, const std::string& path);

/// Scene::springs and Scene::constraints against VRMC_springBone 1.0's and
/// VRMC_node_constraint 1.0's rules as the reader applies them (nodes that
/// exist, each joint below the one before it, a node in one spring at most, a center above the
/// chain, radii above 0, finite parameters in range; constraint sources that are other nodes,
/// weights from 0 to 1, no cycle): InputError naming `file` and the JSON
/// path (extensions.VRMC_springBone.springs[i].joints[k].node, ...). Springs a verb builds are
/// checked with it before they are written.
void check_spring_bones(const Scene& scene, const std::string& file);

}  // namespace animkit
