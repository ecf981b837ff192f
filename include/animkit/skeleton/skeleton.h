#pragma once
// A kinematic skeleton: joints as frames, each expressed in its parent's frame, with a rest
// pose. Joints are stored parent-before-child so forward kinematics is one linear pass.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "animkit/core/transform.h"

namespace animkit {

struct Skeleton {
  std::vector<int> parents;        ///< parents[j] < j, or -1 for a root
  std::vector<std::string> names;  ///< one per joint (may be empty strings)
  std::vector<Transform> rest;     ///< local rest transform of each joint

  int size() const { return static_cast<int>(parents.size()); }
  /// Index of the first joint with this name, or -1.
  int find(std::string_view name) const;
  /// Throws InputError unless the arrays agree in size and every parent precedes its child.
  void validate() const;
  /// Adds a joint and returns its index; `parent` must already exist (or be -1).
  int add_joint(std::string name, int parent, const Transform& local = Transform());
};

/// Local TRS → local matrices, one per joint.
void local_matrices(std::span<const Transform> locals, std::span<Mat4> out);

/// Forward kinematics: model[j] = model[parent[j]] · local[j] (roots: model = local), in one
/// pass because parents precede children. `locals` and `models` must not alias.
void local_to_model(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models);

namespace detail {
/// Test hooks: the two passes with the kernels chosen explicitly (avx512 = false: the portable
/// ones that CPUs without AVX-512 run), and whether the public functions use AVX-512 here.
void local_matrices_with(std::span<const Transform> locals, std::span<Mat4> out, bool avx512);
void local_to_model_with(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models,
                         bool avx512);
bool fk_uses_avx512();
}  // namespace detail

/// Convenience: the rest pose's model-space matrices.
std::vector<Mat4> rest_model_matrices(const Skeleton& skeleton);

}  // namespace animkit
