#pragma once
// Cages: the coarse closed triangle meshes that drive cage deformers (mean value and Green
// coordinates). Double precision, as the coordinates are computed in double; plain Eigen
// matrices, one row per vertex / face, as libigl passes meshes.
#include <Eigen/Core>
#include <string>

namespace animkit {

using CagePoints = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  ///< m × 3
using CageFaces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;      ///< f × 3, 0-based

/// Throws InputError(file, "face k" or "edge a-b", problem) unless (V, F) is a cage the
/// coordinates are defined for: at least 4 faces, indices in range, no degenerate face (a
/// repeated index or an area below 1e-12 × the squared bounding-box diagonal), every edge
/// shared by exactly two faces that traverse it in opposite directions (closed, edge-manifold,
/// consistently oriented), and oriented outward (positive enclosed volume). Vertices that no
/// face uses are allowed (they get zero weight).
void validate_cage(const CagePoints& V, const CageFaces& F, const std::string& file);

/// Throws InputError(file, ...) unless `deformed` can replace `rest` as the same cage: the same
/// vertex count, the same faces (F_deformed may be empty: "the rest cage's faces"), all finite.
void check_same_cage_topology(const CagePoints& rest, const CageFaces& F_rest, const CagePoints& deformed,
                              const CageFaces& F_deformed, const std::string& file);

/// The box [lo, hi] as a cage: each side cut into n × n squares of 2 triangles, outward
/// oriented, 6n² + 2 vertices and 12n² triangles (n = 9: 488 and 972). The simplest cage to
/// wrap around a mesh (`animkit cage --cage box:N`).
void box_cage(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n, CagePoints& V, CageFaces& F);

/// Diagonal of the cage's bounding box (the length scale of every tolerance).
double cage_size(const CagePoints& V);

}  // namespace animkit
