#pragma once
// BlendingJob's nlerp blend on structure-of-arrays poses (core/soa_pose.h): sixteen joints per
// vector, each of the ten numbers one vertical multiply-add per layer — the job the sampler's
// SoA output (sample_clip into a SoaPose) feeds.
#include <span>

#include "animkit/blend/blending_job.h"
#include "animkit/core/soa_pose.h"

namespace animkit::blend {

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
