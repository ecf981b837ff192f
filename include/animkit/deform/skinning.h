#pragma once
// Skinning jobs: each vertex follows a weighted blend of joint transforms.
// ozz-style: a job is a plain struct of input/output spans, validate() then run(); it owns no
// memory and allocates nothing, so one job can run on disjoint vertex ranges in parallel.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "animkit/core/transform.h"

namespace animkit {

/// The top three rows of an affine 4×4 skinning matrix (world(joint) · inverse bind), row-major.
struct SkinMatrix {
  float m[12];
  static SkinMatrix from(const Mat4& a);
  Mat4 to_mat4() const;
};

/// palette[i] = world[joint_nodes[i]] · inverse_bind[i].
void skinning_palette(std::span<const Mat4> joint_world, std::span<const Mat4> inverse_bind, std::span<SkinMatrix> out);

/// DualQuaternion is dual_quaternion_skinning.h's DualQuatSkinningJob (pose_scene dispatches to
/// it); SkinningJob itself runs only Linear and Rigid.
enum class SkinningMethod { Linear, Rigid, DualQuaternion };

/// Linear blend skinning: p' = (Σ_k w_k M_{j_k}) · p; normals by the blended matrix's linear
/// part (exact for rigid joints; with scaled joints, renormalise afterwards). Rigid skinning:
/// each vertex follows its heaviest joint alone (ties: the first slot).
/// Influences are `influences` slots per vertex; weights are expected to sum to 1 (the glTF
/// importer normalises them).
struct SkinningJob {
  SkinningMethod method = SkinningMethod::Linear;
  std::span<const SkinMatrix> palette;
  int influences = 4;
  std::span<const uint16_t> joints;     ///< vertex_count × influences
  std::span<const float> weights;       ///< vertex_count × influences
  std::span<const float> in_positions;  ///< vertex_count × 3
  std::span<const float> in_normals;    ///< vertex_count × 3, or empty
  std::span<float> out_positions;       ///< vertex_count × 3
  std::span<float> out_normals;         ///< vertex_count × 3, or empty (then normals are skipped)

  size_t vertex_count() const { return in_positions.size() / 3; }
  /// Sizes agree, spans do not alias and (with `check_joint_indices`, an O(n) scan) every joint
  /// index is inside the palette. Returns false and fills `why` (if given) otherwise.
  bool validate(std::string* why = nullptr, bool check_joint_indices = true) const;
  /// Runs on vertices [begin, end) (all by default). Checks the sizes (O(1)) but not the joint
  /// indices, which the caller validates once per mesh (the glTF importer does); returns false
  /// if the sizes disagree.
  bool run(size_t begin = 0, size_t end = SIZE_MAX) const;
};

/// Validates, then runs the job on `threads` threads (0: every hardware thread) over contiguous
/// vertex ranges; nothing is written unless the whole job is valid.
bool run_parallel(const SkinningJob& job, int threads);

}  // namespace animkit
