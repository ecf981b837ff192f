#pragma once
// Blending sampled poses at run time, in the job style of ozz-animation: spans in and out,
// validate() and run(), no allocation once the context is warm. Layers are weighted local
// poses (a clip sampled by sample_clip), each with an optional per-joint mask; additive layers
// are deltas from a reference pose (make_additive) applied on top. Where the layers' total
// weight at a joint is below `threshold`, the rest pose fills the remainder (so a total of 0
// gives the rest pose).
#include <span>
#include <vector>

#include "animkit/core/transform.h"

namespace animkit::blend {

struct BlendingLayer {
  std::span<const Transform> pose;       ///< local TRS per joint
  float weight = 0;                      ///< the layer's weight (finite, ≥ 0; 0 skips it)
  std::span<const float> joint_weights;  ///< per-joint mask multiplying `weight` (finite, ≥ 0); empty: all 1
};

/// How rotations are averaged.
enum class RotationBlend : unsigned char {
  /// Weighted sum of the quaternions, each turned to the hemisphere of the sum so far, then
  /// normalised (ozz-animation's blending; order-independent, the fastest).
  Nlerp,
  /// Running slerp in layer order: q ← slerp(q, q_i, w_i / (W + w_i)), the way three.js's
  /// AnimationMixer accumulates actions (exact for two layers: slerp by the second's share).
  /// Additive layers likewise by slerp from the identity.
  Slerp,
};

/// Scratch memory of a BlendingJob (per-joint accumulated weights), reused across runs.
struct BlendingContext {
  std::vector<float> accumulated;
};

struct BlendingJob {
  std::span<const BlendingLayer> layers;
  /// Deltas (translation added, rotation multiplied on the right, scale multiplied) scaled by
  /// their weights: t += w·Δt, q ← q·blend(1, Δq, w), s ← s ⊙ (1 + w·(Δs − 1)).
  std::span<const BlendingLayer> additive_layers;
  std::span<const Transform> rest;  ///< the rest pose: its size is the joint count
  /// Below this total weight at a joint the rest pose takes the remainder (threshold − total);
  /// above it the layers are normalised by their total. 1 gives three.js's rule (a total
  /// under 1 is completed by the rest pose); must be > 0.
  float threshold = 0.1f;
  RotationBlend rotation = RotationBlend::Nlerp;
  BlendingContext* context = nullptr;  ///< required: the accumulated weights live there
  std::span<Transform> output;         ///< as many as `rest`; may not alias any input

  /// Every span as long as the rest pose (masks too, when given), weights finite and ≥ 0,
  /// threshold > 0 and finite, a context given.
  bool validate() const;
  /// Blends into `output`; false (output untouched) when validate() fails.
  bool run() const;
};

}  // namespace animkit::blend
