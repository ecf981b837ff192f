#pragma once
// A pose as structure of arrays: each of a joint's ten numbers (translation x y z, rotation
// x y z w, scale x y z) in its own array, joints side by side, every array padded to a multiple
// of 16 joints — ozz-animation's SoaTransform idea at the width of an AVX-512 register, so that
// a blend is one vertical multiply-add per number for 16 joints at once. SoaBlendingJob blends
// such poses; to_soa / from_soa convert from and to the Transform arrays the sampler writes.
#include <span>
#include <vector>

#include "animkit/blend/blending_job.h"
#include "animkit/core/transform.h"

namespace animkit::blend {

class SoaPose {
 public:
  enum Component { Tx, Ty, Tz, Qx, Qy, Qz, Qw, Sx, Sy, Sz, Count };
  SoaPose() = default;
  explicit SoaPose(size_t joints) { resize(joints); }
  void resize(size_t joints);
  size_t joints() const { return joints_; }
  size_t stride() const { return stride_; }  ///< floats per component array (joints rounded up to 16)
  float* operator[](Component c) { return data_.data() + c * stride_; }
  const float* operator[](Component c) const { return data_.data() + c * stride_; }

 private:
  size_t joints_ = 0, stride_ = 0;
  std::vector<float> data_;  // padding lanes hold the identity transform
};

/// Transform array → SoaPose (resized to match) and back (`out` as long as the pose).
void to_soa(std::span<const Transform> pose, SoaPose& out);
void from_soa(const SoaPose& pose, std::span<Transform> out);

struct SoaBlendingLayer {
  const SoaPose* pose = nullptr;
  float weight = 0;
  std::span<const float> joint_weights;  ///< per joint, or empty: all 1
};

/// BlendingJob's nlerp blend (the same rules and results, to float rounding) on SoA poses.
struct SoaBlendingJob {
  std::span<const SoaBlendingLayer> layers;
  std::span<const SoaBlendingLayer> additive_layers;
  const SoaPose* rest = nullptr;
  float threshold = 0.1f;
  BlendingContext* context = nullptr;  ///< per-joint accumulated weights (only with masks)
  SoaPose* output = nullptr;           ///< resized beforehand to the rest pose's joints; may not alias an input

  bool validate() const;
  bool run() const;
};

}  // namespace animkit::blend
