#pragma once
// Green coordinates (Lipman, Levin and Cohen-Or 2008): a point η inside a closed triangle cage
// is η = Σ_i φ_i(η) v_i + Σ_j ψ_j(η) n_j (Green's third identity for the linear function), with
// φ over the cage vertices and ψ over the faces' outward unit normals. Deforming the cage to
// v'_i, the point goes to Σ φ_i v'_i + Σ ψ_j s_j n'_j, where s_j is the paper's per-face
// stretch factor: the map is quasi-conformal, and rotations, uniform scalings and translations
// of the cage are reproduced exactly.
#include <Eigen/Core>

#include "animkit/deform/cage_mesh.h"
#include "animkit/deform/mean_value_coordinates.h"

namespace animkit {

/// phi (points × cage vertices) and psi (points × faces) for every row of P. The cage should
/// have passed validate_cage() (outward orientation matters here). Defined for points inside
/// the cage: outside, Σ φ_i is 0 instead of 1 (green_outside_points() finds such points).
/// Runs on `threads` threads over the points (0: all hardware threads).
void green_coordinates(const CagePoints& V, const CageFaces& F, const CagePoints& P, CageWeightMatrix& phi,
                       CageWeightMatrix& psi, int threads = 0);

/// Row indices of P whose Σ φ_i is not 1 (to 1e-6): points outside (or on) the cage.
std::vector<Eigen::Index> green_outside_points(const CageWeightMatrix& phi);

/// The deformed cage's scaled face normals s_j n'_j (f × 3), one row per face:
/// n'_j the outward unit normal of deformed face j and, with u, v its rest edge vectors
/// (v1 − v0, v2 − v0) and u', v' the deformed ones,
/// s_j = √(‖u'‖²‖v‖² − 2 (u'·v')(u·v) + ‖v'‖²‖u‖²) / (√8 · area(rest face j)).
void green_scaled_normals(const CagePoints& rest, const CagePoints& deformed, const CageFaces& F, CagePoints& out);

}  // namespace animkit
