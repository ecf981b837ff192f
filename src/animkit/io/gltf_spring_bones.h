#pragma once
// VRMC_springBone 1.0 in a glTF document (private to io): read into SpringBones with every
// problem an InputError naming the JSON path, written back as the extension's JSON.
#include <nlohmann/json.hpp>
#include <string>

#include "animkit/scene/scene.h"

namespace animkit::detail {

/// The document's extensions.VRMC_springBone (empty when there is none; a specVersion other
/// than "1.0" is a warning and the extension is left alone). Needs scene.nodes.
SpringBones read_spring_bones(const nlohmann::json& doc, const std::string& file, const Scene& scene);

/// The extension object for `springs` (every joint parameter written, defaults included).
nlohmann::json spring_bones_json(const SpringBones& springs);

/// The rules read_spring_bones checks, on springs built elsewhere (e.g. by `springs add`):
/// InputError naming `file` and the JSON path under extensions.VRMC_springBone.
void check_spring_bones(const SpringBones& springs, const Scene& scene, const std::string& file);

}  // namespace animkit::detail
