#pragma once
// Mean value coordinates for closed triangle cages (Ju, Schaefer and Warren 2005): every point
// x gets weights w_i(x) over the cage vertices with Σ w_i = 1 and Σ w_i v_i = x (linear
// precision), smooth inside and outside the cage, interpolating on it.
#include <Eigen/Core>

#include "animkit/deform/cage_mesh.h"

namespace animkit {

/// Row-major points × cage-vertices weights (double: linear precision holds to ~1e-12).
using CageWeightMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// W.row(p) = the mean value coordinates of P.row(p) with respect to the cage (V, F), which
/// should have passed validate_cage(). Robust everywhere: a point within 1e-12 × cage size of
/// a cage vertex gets that vertex's indicator, a point within that distance of a face (or
/// edge) the face's barycentric coordinates, and faces coplanar with a point but not
/// containing it are skipped, as Ju et al. prescribe; near the cage, the angles are computed
/// in forms that keep full precision (atan2 arcs, the tetrahedron volume from the face
/// normal), so linear precision holds to ~1e-12 down to the switch. Points outside the cage
/// are valid. Runs on `threads` threads
/// over the points (0: all hardware threads).
void mean_value_coordinates(const CagePoints& V, const CageFaces& F, const CagePoints& P, CageWeightMatrix& W,
                            int threads = 0);

}  // namespace animkit
