#pragma once
// Dual quaternion skinning (Kavan, Collins, Žára and O'Sullivan 2007/2008): each vertex follows
// the normalised blend of its joints' dual quaternions, a rigid transform, so twisting joints
// keep their volume where linear blend skinning collapses them ("candy wrapper").
// ozz-style like SkinningJob: a job of spans, validate() then run(begin, end), no allocation.
#include <cstdint>
#include <span>
#include <string>

#include "animkit/deform/skinning.h"

namespace animkit {

/// A unit dual quaternion q_r + ε q_d (x, y, z, w each): rotation q_r, translation
/// t = 2 q_d q_r*.
struct DualQuat {
  float real[4];
  float dual[4];
};

/// The non-rigid part of a skinning matrix in two-phase skinning: M = [R | t] · [S | 0] with
/// S = the symmetric stretch of the polar decomposition, applied (blended linearly) before the
/// rigid part (Kavan et al. 2008, §"Non-rigid transformations"). Row-major 3×3.
struct StretchMatrix {
  float m[9];
};

/// Converts skinning matrices (world · inverse bind) to dual quaternions by polar
/// decomposition, M's 3×3 part = R · S. `stretch` (same size, or empty) receives S; the return
/// value tells whether any joint is non-rigid (some S differs from the identity by more than
/// 1e-5), i.e. whether the job needs `stretch`. Throws nothing; returns false with `why` set
/// (naming the palette entry) for a matrix that mirrors or is singular (det ≤ 0) or not finite:
/// no rotation represents it.
bool dual_quaternion_palette(std::span<const SkinMatrix> matrices, std::span<DualQuat> out,
                             std::span<StretchMatrix> stretch, bool* non_rigid, std::string* why);

/// Blends each vertex's joint dual quaternions after aligning them with its heaviest
/// influence's hemisphere (q and −q are the same rotation; without alignment the blend takes
/// the long way round), normalises, and applies the rigid transform to positions and normals.
/// With `stretch` (from dual_quaternion_palette, one per palette entry), the blended stretch
/// Σ w_k S_k is applied first, to normals as its inverse transpose (normals then need
/// renormalising, as with LBS). Weights are expected to sum to 1.
struct DualQuatSkinningJob {
  std::span<const DualQuat> palette;
  std::span<const StretchMatrix> stretch;  ///< empty: every joint is rigid (the fast path)
  int influences = 4;
  std::span<const uint16_t> joints;     ///< vertex_count × influences
  std::span<const float> weights;       ///< vertex_count × influences
  std::span<const float> in_positions;  ///< vertex_count × 3
  std::span<const float> in_normals;    ///< vertex_count × 3, or empty
  std::span<float> out_positions;       ///< vertex_count × 3
  std::span<float> out_normals;         ///< vertex_count × 3, or empty (normals skipped)

  size_t vertex_count() const { return in_positions.size() / 3; }
  /// Sizes agree, buffers do not overlap, `stretch` is empty or one per palette entry and (with
  /// `check_joint_indices`, O(n)) every joint index is inside the palette.
  bool validate(std::string* why = nullptr, bool check_joint_indices = true) const;
  /// Vertices [begin, end); checks sizes (O(1)), not joint indices; false if they disagree.
  bool run(size_t begin = 0, size_t end = SIZE_MAX) const;
};

/// Validates once, then runs on `threads` threads (0: every hardware thread) over contiguous
/// vertex ranges.
bool run_parallel(const DualQuatSkinningJob& job, int threads);

}  // namespace animkit
