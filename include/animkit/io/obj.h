#pragma once
// Wavefront OBJ output of posed geometry (one object per mesh instance, positions + normals),
// and OBJ input of plain triangle meshes (cages, meshes to embed in them).
#include <functional>
#include <string>
#include <vector>

#include "animkit/deform/cage_mesh.h"
#include "animkit/scene/pose.h"

namespace animkit {

/// Writes every posed mesh instance as an OBJ group "node<i>_<name>" with its triangles.
/// Written to a temporary file and renamed (no partial output on error).
void save_posed_obj(const Scene& scene, const PosedScene& posed, const std::string& path);

/// An OBJ file's geometry: every `v` (double, as written) and every `f`, fan-triangulated.
struct ObjMesh {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> positions;
  std::vector<uint32_t> triangles;  ///< 3 per triangle, 0-based
  std::vector<int> triangle_lines;  ///< the line of the `f` statement each triangle comes from
  size_t triangle_count() const { return triangles.size() / 3; }
};

/// Reads `v` and `f` statements (`f` with v, v/vt, v//vn or v/vt/vn references, negative =
/// relative, polygons fanned into triangles); `vn`, `vt`, `o`, `g`, `s`, `usemtl`, `mtllib`,
/// `l`, `p` and comments are skipped, other statements skipped with one warning. Throws
/// InputError(path, "line N", ...) for a malformed number, a face with fewer than 3 vertices or
/// a reference to a vertex that does not exist (yet).
ObjMesh load_obj(const std::string& path);
ObjMesh parse_obj(const char* data, size_t size, const std::string& name);

/// The mesh's triangles as cage faces.
CageFaces cage_faces(const ObjMesh& mesh);

/// Runs `check` (a cage validation that names "face k") and renames a face to the line of its
/// `f` statement in the OBJ file (InputError "line N (face k)"), which is what the user edits.
void with_obj_face_lines(const ObjMesh& mesh, const std::function<void()>& check);

/// An OBJ file read as a cage: closed, oriented, triangles (validate_cage), errors at its lines.
ObjMesh load_obj_cage(const std::string& path);
/// An OBJ file read as a pose of `rest` (a deformed or keyed cage): the same vertex count and
/// faces (check_same_cage_topology), errors at its lines.
ObjMesh load_obj_cage_pose(const std::string& path, const ObjMesh& rest);

/// Writes positions and triangles (no normals) as one object `name`, atomically.
void save_obj(const ObjMesh& mesh, const std::string& path, const std::string& name = "mesh");

}  // namespace animkit
