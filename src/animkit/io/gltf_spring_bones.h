#pragma once
// VRMC_springBone 1.0 and VRMC_node_constraint 1.0 in a glTF document (private to io): read
// with every problem an InputError naming the JSON path, written back as the extensions' JSON.
#include <nlohmann/json.hpp>
#include <string>

#include "animkit/scene/scene.h"

namespace animkit::detail {

/// The document's extensions.VRMC_springBone (empty when there is none; a specVersion other
/// than "1.0" is a warning and the extension is left alone). Needs scene.nodes.
SpringBones read_spring_bones(const nlohmann::json& doc, const std::string& file, const Scene& scene);

/// The extension object for `springs` (every joint parameter written, defaults included).
nlohmann::json spring_bones_json(const SpringBones& springs);

/// Every node's extensions.VRMC_node_constraint, in node order (none: empty; a specVersion
/// other than "1.0" is a warning and that node's constraint is left alone).
std::vector<NodeConstraint> read_node_constraints(const nlohmann::json& doc, const std::string& file,
                                                  const Scene& scene);

/// Constraints against VRMC_node_constraint's rules: nodes that exist, a source that is
/// another node, a node constrained once at most, weights from 0 to 1, no cycle (in three-vrm's
/// order: a constraint waits for the constrained nodes above its source, and an aim for those
/// above its node). InputError naming the JSON path.
void check_node_constraints(const std::vector<NodeConstraint>& constraints, const Scene& scene,
                            const std::string& file);

/// A VRM's humanoid bones (extensions.VRMC_vrm.humanoid.humanBones: {"hips": {"node": 3}, ...},
/// or VRM 0.x's extensions.VRM.humanoid.humanBones: [{"bone": "hips", "node": 3}, ...]); empty
/// when the file has neither. InputError naming the JSON path for a node that does not exist or
/// a bone given twice.
std::vector<std::pair<std::string, int>> read_vrm_humanoid(const nlohmann::json& doc, const std::string& file,
                                                           const Scene& scene);

/// A node's VRMC_node_constraint extension object for `c`.
nlohmann::json node_constraint_json(const NodeConstraint& c);

/// The rules read_spring_bones checks, on springs built elsewhere (e.g. by `springs add`):
/// InputError naming `file` and the JSON path under extensions.VRMC_springBone.
void check_spring_bones(const SpringBones& springs, const Scene& scene, const std::string& file);

}  // namespace animkit::detail
