#include "animkit/deform/cage_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <unordered_map>
#include <vector>

#include "animkit/core/error.h"

namespace animkit {

double cage_size(const CagePoints& V) {
  if (V.rows() == 0) return 0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

void box_cage(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n, CagePoints& V, CageFaces& F) {
  std::map<std::array<int, 3>, int> index;  // lattice coordinates → vertex (shared edges)
  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> faces;
  auto vertex = [&](std::array<int, 3> g) {
    auto [it, fresh] = index.emplace(g, static_cast<int>(verts.size()));
    if (fresh) {
      Eigen::Vector3d p;
      for (int c = 0; c < 3; ++c) p[c] = lo[c] + (hi[c] - lo[c]) * g[c] / n;
      verts.push_back(p);
    }
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;  // (a, b, axis) is right-handed
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> g;
            g[axis] = side * n;
            g[a] = i + di;
            g[b] = j + dj;
            return vertex(g);
          };
          const int v00 = at(0, 0), v10 = at(1, 0), v11 = at(1, 1), v01 = at(0, 1);
          // a × b = +axis: counter-clockwise in (a, b) faces +axis, so that is the far side.
          if (side == 1) {
            faces.emplace_back(v00, v10, v11);
            faces.emplace_back(v00, v11, v01);
          } else {
            faces.emplace_back(v00, v11, v10);
            faces.emplace_back(v00, v01, v11);
          }
        }
    }
  V.resize(verts.size(), 3);
  for (size_t i = 0; i < verts.size(); ++i) V.row(i) = verts[i].transpose();
  F.resize(faces.size(), 3);
  for (size_t i = 0; i < faces.size(); ++i) F.row(i) = faces[i].transpose();
}

static std::string face_name(Eigen::Index f) { return "face " + std::to_string(f); }
static std::string edge_name(int a, int b) { return "edge " + std::to_string(a) + "-" + std::to_string(b); }

void validate_cage(const CagePoints& V, const CageFaces& F, const std::string& file) {
  if (V.rows() < 4 || F.rows() < 4)
    throw InputError(file, "",
                     "a cage needs at least 4 vertices and 4 faces (it has " + std::to_string(V.rows()) + " and " +
                         std::to_string(F.rows()) + ")");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite()) throw InputError(file, "vertex " + std::to_string(i), "is not finite");
  const double size = cage_size(V);
  if (!(size > 0)) throw InputError(file, "", "every cage vertex is at the same place");
  const double min_area = 1e-12 * size * size;

  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw InputError(file, face_name(f),
                         "vertex index " + std::to_string(F(f, k)) + " is outside the " + std::to_string(V.rows()) +
                             " cage vertices");
    if (a == b || b == c || a == c) throw InputError(file, face_name(f), "is degenerate (a vertex index repeats)");
    const double area = 0.5 * (V.row(b) - V.row(a)).cross(V.row(c) - V.row(a)).norm();
    if (!(area > min_area)) throw InputError(file, face_name(f), "is degenerate (zero area)");
  }

  // Each undirected edge must be used by exactly two faces, once in each direction: that is
  // closedness, edge-manifoldness and consistent orientation in one pass.
  struct Use {
    int count = 0;
    int face = -1, from = -1;  // the first face using it and the direction it goes (from → other)
    int second = -1;
  };
  std::unordered_map<uint64_t, Use> edges;
  edges.reserve(static_cast<size_t>(F.rows()) * 2);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      const uint64_t key = (uint64_t(std::min(a, b)) << 32) | uint64_t(std::max(a, b));
      Use& u = edges[key];
      if (++u.count == 1) {
        u.face = static_cast<int>(f);
        u.from = a;
      } else if (u.count == 2) {
        u.second = static_cast<int>(f);
        if (u.from == a)
          throw InputError(file, face_name(f),
                           "is oriented inconsistently with face " + std::to_string(u.face) + " (both traverse " +
                               edge_name(a, b) + " in the same direction)");
      } else {
        throw InputError(file, face_name(f),
                         "makes " + edge_name(std::min(a, b), std::max(a, b)) + " non-manifold (shared by faces " +
                             std::to_string(u.face) + ", " + std::to_string(u.second) + " and " + std::to_string(f) +
                             ")");
      }
    }
  for (const auto& [key, u] : edges)
    if (u.count == 1)
      throw InputError(file, face_name(u.face),
                       "has " + edge_name(int(key >> 32), int(key & 0xffffffffu)) +
                           " that no other face shares: the cage is not closed");

  // Enclosed volume (divergence theorem): negative means the faces point inward.
  double volume = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) volume += V.row(F(f, 0)).dot(V.row(F(f, 1)).cross(V.row(F(f, 2))));
  volume /= 6;
  if (!(volume > 0))
    throw InputError(file, "", "the faces are oriented inward (the enclosed volume is negative); reverse every face");
}

void check_same_cage_topology(const CagePoints& rest, const CageFaces& F_rest, const CagePoints& deformed,
                              const CageFaces& F_deformed, const std::string& file) {
  if (deformed.rows() != rest.rows())
    throw InputError(file, "",
                     "the deformed cage has " + std::to_string(deformed.rows()) + " vertices, the cage " +
                         std::to_string(rest.rows()));
  for (Eigen::Index i = 0; i < deformed.rows(); ++i)
    if (!deformed.row(i).allFinite()) throw InputError(file, "vertex " + std::to_string(i), "is not finite");
  if (F_deformed.rows() == 0) return;
  if (F_deformed.rows() != F_rest.rows())
    throw InputError(file, "",
                     "the deformed cage has " + std::to_string(F_deformed.rows()) + " faces, the cage " +
                         std::to_string(F_rest.rows()));
  for (Eigen::Index f = 0; f < F_rest.rows(); ++f)
    if (F_deformed.row(f) != F_rest.row(f))
      throw InputError(
          file, face_name(f),
          "differs from the cage's face " + std::to_string(f) + " (the deformed cage must have the same topology)");
}

}  // namespace animkit
