#pragma once
// Plain geometry arrays shared by the deformers: float, as meshes are stored in files.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace animkit {

/// N×3 row-major float points (x0 y0 z0 x1 ...), the layout of a glTF POSITION accessor.
using Points = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// A sparse morph target in delta form: only the vertices it moves are stored.
struct MorphTarget {
  std::string name;
  std::vector<uint32_t> indices;  ///< vertices with a non-zero position or normal delta
  Points position_deltas;         ///< one row per index
  Points normal_deltas;           ///< one row per index, or empty
};

/// Per-vertex joint influences, `per_vertex` slots each (4 per glTF JOINTS_n/WEIGHTS_n set).
/// Unused slots have weight 0. Joint indices index the skin's joint list.
struct Influences {
  int per_vertex = 0;
  std::vector<uint16_t> joints;  ///< vertex_count × per_vertex
  std::vector<float> weights;    ///< vertex_count × per_vertex

  size_t vertex_count() const { return per_vertex ? weights.size() / per_vertex : 0; }
};

}  // namespace animkit
