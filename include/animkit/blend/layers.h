#pragma once
// Layers of a scene's clips blended over time, as `animkit blend`, `pose --layer` and
// `render --layer` describe them: each layer a clip (looped) with a weight, an optional mask
// (joints and everything below them) and an additive flag (made additive against its own first
// frame). Built once (LayerBlend), posed at any time or baked into a clip. With nlerp (the
// default) each layer is sampled into a structure-of-arrays pose and blended by SoaBlendingJob;
// with slerp (three.js's rule) through Transform arrays and BlendingJob.
#include <span>
#include <string>
#include <vector>

#include "animkit/blend/blending_job.h"
#include "animkit/blend/soa_blending_job.h"
#include "animkit/scene/scene.h"

namespace animkit::blend {

struct Layer {
  int clip = -1;
  float weight = 1;
  std::vector<float> mask;  ///< per joint (1 inside the mask, 0 outside), or empty: every joint
  bool additive = false;
};

/// "CLIP[:WEIGHT][:mask=JOINT,JOINT...][:additive]" — a clip by name or index, a weight (finite,
/// ≥ 0; default 1), joints whose subtrees the layer drives (names may hold ':', as Mixamo's do:
/// the mask runs to the end or to ":additive"), and whether it is additive. InputError naming
/// `option` for an unknown clip or joint (with the closest names) or a bad weight.
Layer parse_layer(const std::string& text, const Scene& scene, const std::string& option = "--layer");

class LayerBlend {
 public:
  /// Prepares the layers (additive clips made, cursors and buffers allocated). InputError
  /// naming `source` for no layers, or only additive ones.
  LayerBlend(const Scene& scene, std::vector<Layer> layers, RotationBlend rotation = RotationBlend::Nlerp,
             float threshold = 0.1f);
  /// The blended local pose at time t (each layer's clip looped into its own range).
  void pose_at(float t, std::span<Transform> out);
  /// The blend sampled at `fps` from 0 to `duration` (both ends included) as a LINEAR clip with
  /// a track for every joint and path any layer animates. 0 for either: the first layer's frame
  /// rate (else 30) and the longest normal layer's duration.
  Clip bake(double fps, double duration, const std::string& name);
  /// The blend at time t alone: one key at t on every joint's translation, rotation and scale.
  Clip snapshot(float t, const std::string& name);

 private:
  const Scene* scene_;
  std::vector<Layer> layers_;
  std::vector<Clip> additive_clips_;  // per layer (empty for normal ones)
  std::vector<SamplingCursor> cursors_;
  std::vector<std::vector<float>> weights_;
  // Slerp: Transform arrays and BlendingJob.
  std::vector<std::vector<Transform>> poses_;
  std::vector<BlendingLayer> normal_, additive_;
  // Nlerp: SoA poses and SoaBlendingJob.
  std::vector<SoaPose> soa_poses_;
  SoaPose soa_rest_, soa_identity_, soa_out_;
  std::vector<SoaBlendingLayer> soa_normal_, soa_additive_;
  BlendingContext context_;
  RotationBlend rotation_;
  float threshold_;
};

}  // namespace animkit::blend
