#pragma once
// Procedural cages and real meshes for the cage-deformer tests and benchmarks' checks.
#include <Eigen/Geometry>
#include <map>
#include <string>

#include "../test_support.h"
#include "animkit/deform/cage_mesh.h"
#include "animkit/io/gltf.h"

namespace animkit::test {

using animkit::box_cage;  // the library's (cage_mesh.h)

/// An icosphere (outward): level 0 is the icosahedron (12 vertices, 20 faces), each level
/// splits every triangle in 4.
inline void icosphere(const Eigen::Vector3d& center, double radius, int level, CagePoints& V, CageFaces& F) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<Eigen::Vector3i> f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, fresh] = mid.emplace(key, static_cast<int>(v.size()));
      if (fresh) v.push_back((v[a] + v[b]).normalized());
      return it->second;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      g.emplace_back(tri[0], a, c);
      g.emplace_back(tri[1], b, a);
      g.emplace_back(tri[2], c, b);
      g.emplace_back(a, b, c);
    }
    f = g;
  }
  V.resize(v.size(), 3);
  for (size_t i = 0; i < v.size(); ++i) V.row(i) = (center + radius * v[i]).transpose();
  F.resize(f.size(), 3);
  for (size_t i = 0; i < f.size(); ++i) F.row(i) = f[i].transpose();
}

/// Positions of every primitive of every mesh of a glTF asset (bind pose, mesh space), double.
inline CagePoints asset_points(const std::string& rel) {
  const Scene s = load_gltf(gltf_asset(rel));
  Eigen::Index n = 0;
  for (const Mesh& m : s.meshes)
    for (const Primitive& p : m.primitives) n += p.positions.rows();
  CagePoints P(n, 3);
  Eigen::Index at = 0;
  for (const Mesh& m : s.meshes)
    for (const Primitive& p : m.primitives) {
      P.middleRows(at, p.positions.rows()) = p.positions.cast<double>();
      at += p.positions.rows();
    }
  return P;
}

/// Box around P enlarged by `margin` × its diagonal on every side.
inline void enclosing_box(const CagePoints& P, double margin, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = P.colwise().minCoeff().transpose();
  hi = P.colwise().maxCoeff().transpose();
  const double d = (hi - lo).norm() * margin;
  lo.array() -= d;
  hi.array() += d;
}

/// Applies x ↦ A x + b to every row.
inline CagePoints affine(const CagePoints& P, const Eigen::Matrix3d& A, const Eigen::Vector3d& b) {
  CagePoints out = P * A.transpose();
  out.rowwise() += b.transpose();
  return out;
}

inline double diagonal(const CagePoints& P) { return (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm(); }

/// A mesh (points) and its cage.
struct Rig {
  CagePoints mesh, cage;
  CageFaces faces;
};

/// CesiumMan's vertices inside a box cage of n×n×n cells.
inline Rig cesium_in_box(int n = 3, double margin = 0.05) {
  Rig r;
  r.mesh = asset_points("CesiumMan.glb");
  Eigen::Vector3d lo, hi;
  enclosing_box(r.mesh, margin, lo, hi);
  box_cage(lo, hi, n, r.cage, r.faces);
  return r;
}

}  // namespace animkit::test
