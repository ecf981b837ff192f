#include "animkit/deform/blend_shapes.h"

#include <cassert>

namespace animkit {

MorphTarget make_sparse_target(const Points& position_deltas, const Points& normal_deltas, std::string name) {
  MorphTarget t;
  t.name = std::move(name);
  const bool has_normals = normal_deltas.rows() == position_deltas.rows() && normal_deltas.rows() > 0;
  for (Eigen::Index i = 0; i < position_deltas.rows(); ++i) {
    const bool moves = !position_deltas.row(i).isZero(0) || (has_normals && !normal_deltas.row(i).isZero(0));
    if (moves) t.indices.push_back(static_cast<uint32_t>(i));
  }
  t.position_deltas.resize(t.indices.size(), 3);
  if (has_normals) t.normal_deltas.resize(t.indices.size(), 3);
  for (size_t k = 0; k < t.indices.size(); ++k) {
    t.position_deltas.row(k) = position_deltas.row(t.indices[k]);
    if (has_normals) t.normal_deltas.row(k) = normal_deltas.row(t.indices[k]);
  }
  return t;
}

void apply_blend_shapes(const Points& base, std::span<const MorphTarget> targets, std::span<const float> weights,
                        Points& out) {
  out = base;
  const size_t n = std::min(targets.size(), weights.size());
  for (size_t i = 0; i < n; ++i) {
    const float w = weights[i];
    if (w == 0) continue;
    const MorphTarget& t = targets[i];
    for (size_t k = 0; k < t.indices.size(); ++k) out.row(t.indices[k]) += w * t.position_deltas.row(k);
  }
}

void apply_blend_shape_normals(const Points& base_normals, std::span<const MorphTarget> targets,
                               std::span<const float> weights, Points& out) {
  out = base_normals;
  const size_t n = std::min(targets.size(), weights.size());
  bool moved = false;
  for (size_t i = 0; i < n; ++i) {
    const float w = weights[i];
    const MorphTarget& t = targets[i];
    if (w == 0 || t.normal_deltas.rows() == 0) continue;
    moved = true;
    for (size_t k = 0; k < t.indices.size(); ++k) out.row(t.indices[k]) += w * t.normal_deltas.row(k);
  }
  if (!moved) return;
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    const float len = out.row(r).norm();
    if (len > 0) out.row(r) /= len;
  }
}

}  // namespace animkit
