#pragma once
// Format dispatch: one entry point for every scene file animkit reads.
#include <string>

#include "animkit/scene/scene.h"

namespace animkit {

/// Loads a scene, choosing the reader by content (GLB magic) and extension (.gltf, .glb).
/// Throws InputError for an unknown format or a malformed file.
Scene load_scene(const std::string& path);

}  // namespace animkit
