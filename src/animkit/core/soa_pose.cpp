#include "animkit/core/soa_pose.h"

#include <algorithm>

namespace animkit {

void SoaPose::resize(size_t joints) {
  joints_ = joints;
  stride_ = (joints + 15) / 16 * 16;
  data_.assign(Count * stride_, 0.0f);
  // Padding (and the new pose) as identities: unit rotations and scales.
  std::fill(data_.begin() + Qw * stride_, data_.begin() + (Qw + 1) * stride_, 1.0f);
  for (Component c : {Sx, Sy, Sz}) std::fill(data_.begin() + c * stride_, data_.begin() + (c + 1) * stride_, 1.0f);
}

void to_soa(std::span<const Transform> pose, SoaPose& out) {
  if (out.joints() != pose.size()) out.resize(pose.size());
  float* c[SoaPose::Count];
  for (int k = 0; k < SoaPose::Count; ++k) c[k] = out[static_cast<SoaPose::Component>(k)];
  for (size_t j = 0; j < pose.size(); ++j) {
    const Transform& t = pose[j];
    c[0][j] = t.translation.x(), c[1][j] = t.translation.y(), c[2][j] = t.translation.z();
    c[3][j] = t.rotation.x(), c[4][j] = t.rotation.y(), c[5][j] = t.rotation.z(), c[6][j] = t.rotation.w();
    c[7][j] = t.scale.x(), c[8][j] = t.scale.y(), c[9][j] = t.scale.z();
  }
}

void from_soa(const SoaPose& pose, std::span<Transform> out) {
  const float* c[SoaPose::Count];
  for (int k = 0; k < SoaPose::Count; ++k) c[k] = pose[static_cast<SoaPose::Component>(k)];
  const size_t n = std::min(out.size(), pose.joints());
  for (size_t j = 0; j < n; ++j) {
    Transform& t = out[j];
    t.translation = Vec3(c[0][j], c[1][j], c[2][j]);
    t.rotation = Quat(c[6][j], c[3][j], c[4][j], c[5][j]);
    t.scale = Vec3(c[7][j], c[8][j], c[9][j]);
  }
}

void copy_pose(const SoaPose& from, SoaPose& to) {
  if (to.joints() != from.joints()) to.resize(from.joints());
  std::copy(from.data().begin(), from.data().end(), to.data().begin());
}

}  // namespace animkit
