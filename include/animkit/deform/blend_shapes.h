#pragma once
// Blend shapes (morph targets) in delta form: x = x0 + Σ_i w_i Δ_i.
#include <span>

#include "animkit/deform/mesh_data.h"

namespace animkit {

/// Builds a sparse target from a dense delta array, skipping rows that are zero in both
/// positions and normals (normals may be empty).
MorphTarget make_sparse_target(const Points& position_deltas, const Points& normal_deltas, std::string name = {});

/// out = base + Σ w_i Δ_i over the targets' position deltas. Targets with weight 0 cost
/// nothing. `out` is resized to base. Normals: pass normal deltas with `normals = true`; the
/// result is renormalised per moved vertex.
void apply_blend_shapes(const Points& base, std::span<const MorphTarget> targets, std::span<const float> weights,
                        Points& out);
void apply_blend_shape_normals(const Points& base_normals, std::span<const MorphTarget> targets,
                               std::span<const float> weights, Points& out);

}  // namespace animkit
