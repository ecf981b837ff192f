#pragma once
// A pose as structure of arrays: each of a joint's ten numbers (translation x y z, rotation
// x y z w, scale x y z) in its own array, joints side by side, every array padded to a multiple
// of 16 joints — ozz-animation's SoaTransform idea at the width of an AVX-512 register, so that
// a blend is one vertical multiply-add per number for 16 joints at once. sample_clip writes it
// (clips/clip.h) and blend::SoaBlendingJob blends it; to_soa / from_soa convert from and to
// Transform arrays.
#include <span>
#include <vector>

#include "animkit/core/transform.h"

namespace animkit {

class SoaPose {
 public:
  enum Component { Tx, Ty, Tz, Qx, Qy, Qz, Qw, Sx, Sy, Sz, Count };
  SoaPose() = default;
  explicit SoaPose(size_t joints) { resize(joints); }
  /// Every joint (and the padding) the identity transform.
  void resize(size_t joints);
  size_t joints() const { return joints_; }
  size_t stride() const { return stride_; }  ///< floats per component array (joints rounded up to 16)
  float* operator[](Component c) { return data_.data() + c * stride_; }
  const float* operator[](Component c) const { return data_.data() + c * stride_; }
  /// All ten arrays, one after the other (Count × stride floats).
  std::span<float> data() { return data_; }
  std::span<const float> data() const { return data_; }

 private:
  size_t joints_ = 0, stride_ = 0;
  std::vector<float> data_;  // padding lanes hold the identity transform
};

/// Transform array → SoaPose (resized to match) and back (`out` as long as the pose).
void to_soa(std::span<const Transform> pose, SoaPose& out);
void from_soa(const SoaPose& pose, std::span<Transform> out);
/// Copies `from` into `to` (resized to match), padding included.
void copy_pose(const SoaPose& from, SoaPose& to);

}  // namespace animkit
