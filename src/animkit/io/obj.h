#pragma once
// Wavefront OBJ output of posed geometry (one object per mesh instance, positions + normals).
#include <string>

#include "animkit/scene/pose.h"

namespace animkit {

/// Writes every posed mesh instance as an OBJ group "node<i>_<name>" with its triangles.
/// Written to a temporary file and renamed (no partial output on error).
void save_posed_obj(const Scene& scene, const PosedScene& posed, const std::string& path);

}  // namespace animkit
