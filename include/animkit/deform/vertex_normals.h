#pragma once
// Vertex normals of a triangle mesh, for geometry whose deformation does not carry normals
// along (cage deformation, meshes read without normals).
#include <cstdint>
#include <span>

#include "animkit/deform/mesh_data.h"

namespace animkit {

/// Area-weighted vertex normals: each triangle adds its un-normalised face normal (twice its
/// area) to its three corners, then every row is normalised. Vertices that no valid triangle
/// touches, or whose normals cancel, get +Y. Indices out of range are skipped. `out` is
/// resized to positions' rows.
void vertex_normals(const float* positions, size_t vertex_count, std::span<const uint32_t> triangles, float* out);
inline void vertex_normals(const Points& positions, std::span<const uint32_t> triangles, Points& out) {
  out.resize(positions.rows(), 3);
  vertex_normals(positions.data(), static_cast<size_t>(positions.rows()), triangles, out.data());
}

}  // namespace animkit
