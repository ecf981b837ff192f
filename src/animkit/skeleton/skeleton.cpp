#include "animkit/skeleton/skeleton.h"

#include <cassert>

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

void local_matrices(std::span<const Transform> locals, std::span<Mat4> out) {
  assert(out.size() >= locals.size());
  for (size_t j = 0; j < locals.size(); ++j)
    out[j] = trs_matrix(locals[j].translation, locals[j].rotation, locals[j].scale);
}

void local_to_model(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models) {
  assert(locals.size() >= parents.size() && models.size() >= parents.size());
  for (size_t j = 0; j < parents.size(); ++j) {
    const int p = parents[j];
    if (p < 0)
      models[j] = locals[j];
    else
      models[j].noalias() = models[p] * locals[j];
  }
}

std::vector<Mat4> rest_model_matrices(const Skeleton& skeleton) {
  std::vector<Mat4> locals(skeleton.size()), models(skeleton.size());
  local_matrices(skeleton.rest, locals);
  local_to_model(skeleton.parents, locals, models);
  return models;
}

}  // namespace animkit
