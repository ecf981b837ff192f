#pragma once
// glTF 2.0 in and out (.gltf with external or embedded buffers, and .glb), through tinygltf
// for the container and JSON; animkit decodes accessors itself, with every bound checked.
#include <string>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

/// Loads a glTF 2.0 file into a Scene. Every problem throws InputError naming the file and the
/// JSON path (e.g. "accessors[4]", "animations[0].samplers[2].input"). Skin weights that do not
/// sum to 1 are normalised (one warning per file); images are not decoded.
Scene load_gltf(const std::string& path);

/// The same from bytes in memory (`name` is used in messages; external URIs resolve against
/// `base_dir`). Used by the fuzzer.
Scene load_gltf_from_memory(const unsigned char* bytes, size_t size, const std::string& name,
                            const std::string& base_dir = "");

/// Writes a scene as glTF 2.0: binary .glb, or .gltf with the buffer embedded as a data URI,
/// chosen by the extension. Written to a temporary file and renamed.
void save_gltf(const Scene& scene, const std::string& path);

}  // namespace animkit
