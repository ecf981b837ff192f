#pragma once
// Cage deformation: a mesh embedded in a cage follows it as one matrix product,
// out = W · controls, where W holds the mesh's coordinates with respect to the rest cage
// (computed once) and the controls are the deformed cage's vertices, followed for Green
// coordinates by its scaled face normals (cage_controls()).
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>

#include "animkit/deform/cage_mesh.h"
#include "animkit/deform/mean_value_coordinates.h"

namespace animkit {

enum class CageMethod { MeanValue, Green };
const char* to_string(CageMethod m);  ///< "mvc", "green"

/// A mesh's coordinates in a cage: one row per mesh vertex, one column per control (cage
/// vertices first, then — Green — cage faces). Dense, or sparse after sparsify_cage_weights().
/// Computed in double; to_float() makes the per-frame copy for float meshes.
template <class Scalar>
struct CageWeightsT {
  using Dense = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Sparse = Eigen::SparseMatrix<Scalar, Eigen::RowMajor, int>;
  CageMethod method = CageMethod::MeanValue;
  Eigen::Index cage_vertices = 0, cage_faces = 0;
  Dense dense;    ///< points × controls; empty when `sparse` is used
  Sparse sparse;  ///< points × controls, when sparsified
  bool is_sparse = false;
  double tolerance = 0;  ///< the τ it was sparsified with (0: exact)
  double cage_size = 0;  ///< bounding-box diagonal of the rest cage (the length scale of ψ)

  Eigen::Index points() const { return is_sparse ? sparse.rows() : dense.rows(); }
  Eigen::Index controls() const { return cage_vertices + (method == CageMethod::Green ? cage_faces : 0); }
  /// Stored (non-zero) weights: points × controls when dense.
  Eigen::Index stored() const { return is_sparse ? sparse.nonZeros() : dense.size(); }
};
using CageWeights = CageWeightsT<double>;
using CageWeightsF = CageWeightsT<float>;

/// Coordinates of every row of `points` in the cage (V, F), validated first (validate_cage;
/// errors name `file`). Green coordinates need every point inside the cage and throw
/// InputError(file, "mesh vertex k", ...) for the first outside one. Multi-threaded over the
/// points (`threads` 0: every hardware thread).
CageWeights compute_cage_weights(const CagePoints& V, const CageFaces& F, const CagePoints& points, CageMethod method,
                                 int threads = 0, const std::string& file = {});

/// Drops the smallest weights of every row, within a budget τ, and stores the rest sparse.
/// Vertex weights (dimensionless, summing to 1) are dropped smallest |w| first while the
/// dropped Σ|w| ≤ τ, and the kept ones rescaled to the row's original sum, so translations are
/// still reproduced exactly. Green face weights ψ (lengths) are dropped while their Σ|ψ| ≤ τ·L,
/// L = the rest cage's bounding-box diagonal. The deformed position then moves by at most
///   ‖Δ‖ ≤ τ/(1−τ) · R + τ · L · s_max,
/// R = the largest distance from the exact vertex part Σ w_j c'_j to a deformed cage vertex (at
/// most the deformed cage's diameter for points inside it), s_max = the largest face stretch
/// factor (Green only). τ = 1e-3 keeps typical interior points within 1e-3 of the cage size.
void sparsify_cage_weights(CageWeights& w, double tolerance);

/// Float copy for deforming float meshes per frame (the error this adds is ~1e-7 of the cage
/// size, below the float rounding of the output).
CageWeightsF to_float(const CageWeights& w);

/// The control points of a deformed cage for `w`: the deformed vertices, then for Green the
/// scaled normals s_j n'_j (green_scaled_normals) of `faces` relative to `rest`.
void cage_controls(CageMethod method, const CagePoints& rest, const CagePoints& deformed, const CageFaces& faces,
                   CagePoints& controls);

/// out = W · controls, multi-threaded over row blocks (one Eigen product per block).
template <class Scalar>
void deform_with_cage(const CageWeightsT<Scalar>& w,
                      const Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>& controls,
                      Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>& out, int threads = 0);

}  // namespace animkit
