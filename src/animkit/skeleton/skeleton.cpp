#include "animkit/skeleton/skeleton.h"

#include "animkit/core/multiversion.h"

#include <cassert>
#include <cstdint>
#include <cstring>

#include "animkit/core/error.h"

namespace animkit {


int Skeleton::find(std::string_view name) const {
  for (int j = 0; j < size(); ++j)
    if (names[j] == name) return j;
  return -1;
}

void Skeleton::validate() const {
  if (names.size() != parents.size() || rest.size() != parents.size())
    throw InputError("", "skeleton", "parents, names and rest pose have different sizes");
  for (int j = 0; j < size(); ++j)
    if (parents[j] < -1 || parents[j] >= j)
      throw InputError("", "joint " + std::to_string(j) + " (" + names[j] + ")",
                       "parent " + std::to_string(parents[j]) + " does not precede it");
}

int Skeleton::add_joint(std::string name, int parent, const Transform& local) {
  assert(parent >= -1 && parent < size());
  parents.push_back(parent);
  names.push_back(std::move(name));
  rest.push_back(local);
  return size() - 1;
}

ANIMKIT_CLONES
void local_matrices(std::span<const Transform> locals, std::span<Mat4> out) {
  assert(out.size() >= locals.size());
  for (size_t j = 0; j < locals.size(); ++j)
    out[j] = trs_matrix(locals[j].translation, locals[j].rotation, locals[j].scale);
}

// True when the bottom row is exactly (+0, +0, +0, 1), as for every TRS matrix (compared as
// bit patterns: branch-free integer ops; a -0 merely takes the general path).
static inline bool is_affine(const Mat4& m) {
  uint32_t b[4];
  std::memcpy(&b[0], &m.coeffRef(3, 0), 4);
  std::memcpy(&b[1], &m.coeffRef(3, 1), 4);
  std::memcpy(&b[2], &m.coeffRef(3, 2), 4);
  std::memcpy(&b[3], &m.coeffRef(3, 3), 4);
  return ((b[0] | b[1] | b[2]) | (b[3] ^ 0x3f800000u)) == 0;
}

// Multiversioned like the skinning kernels: the AVX2/AVX-512 clones broadcast from memory and
// fuse the multiply-adds, which about halves the instruction count per joint.

ANIMKIT_CLONES
void local_to_model(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models) {
  assert(locals.size() >= parents.size() && models.size() >= parents.size());
  for (size_t j = 0; j < parents.size(); ++j) {
    const int p = parents[j];
    if (p < 0) {
      models[j] = locals[j];
      continue;
    }
    const Mat4& P = models[p];
    const Mat4& L = locals[j];
    if (is_affine(P) && is_affine(L)) {
      // Affine · affine: the bottom row of L is (0, 0, 0, 1), so each column of the product
      // needs three (linear part) or three plus one (translation) column terms instead of four
      // multiply-adds, and the bottom row of the result is (0, 0, 0, 1) by construction. This is
      // on the FK dependency chain (a child waits for its parent), so the sums are paired to
      // shorten it.
      Mat4& R = models[j];
      const Eigen::Vector4f p0 = P.col(0), p1 = P.col(1), p2 = P.col(2), p3 = P.col(3);
      for (int c = 0; c < 3; ++c) R.col(c) = (p0 * L(0, c) + p1 * L(1, c)) + p2 * L(2, c);
      R.col(3) = (p0 * L(0, 3) + p1 * L(1, 3)) + (p2 * L(2, 3) + p3);
    } else {
      models[j].noalias() = P * L;
    }
  }
}

std::vector<Mat4> rest_model_matrices(const Skeleton& skeleton) {
  std::vector<Mat4> locals(skeleton.size()), models(skeleton.size());
  local_matrices(skeleton.rest, locals);
  local_to_model(skeleton.parents, locals, models);
  return models;
}

}  // namespace animkit
