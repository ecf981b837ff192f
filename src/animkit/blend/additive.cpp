#include "animkit/blend/additive.h"

namespace animkit::blend {

Clip make_additive(const Clip& clip, std::span<const Transform> reference, int* dropped) {
  Clip out;
  out.name = clip.name;
  out.sample_period = clip.sample_period;
  int skipped = 0;
  for (const Track& tr : clip.tracks) {
    if (tr.path == TrackPath::Weights || tr.target < 0 || static_cast<size_t>(tr.target) >= reference.size()) {
      ++skipped;
      continue;
    }
    Track t = tr;
    const Transform& ref = reference[tr.target];
    const size_t elements = t.values.size() / t.width;
    // In a CUBICSPLINE track elements go in-tangent, value, out-tangent: tangents are
    // differences of values, so a constant offset leaves them and a linear map applies to them.
    const bool cubic = t.interpolation == Interpolation::CubicSpline;
    for (size_t e = 0; e < elements; ++e) {
      float* v = &t.values[e * t.width];
      const bool tangent = cubic && e % 3 != 1;
      if (t.path == TrackPath::Translation) {
        if (!tangent)
          for (int c = 0; c < 3; ++c) v[c] -= ref.translation[c];
      } else if (t.path == TrackPath::Scale) {
        for (int c = 0; c < 3; ++c)
          if (ref.scale[c] != 0) v[c] /= ref.scale[c];
      } else {  // rotation: q_ref⁻¹ · q, linear in q
        const Quat q(v[3], v[0], v[1], v[2]);
        const Quat r = ref.rotation.conjugate() * q;
        v[0] = r.x(), v[1] = r.y(), v[2] = r.z(), v[3] = r.w();
      }
    }
    out.tracks.push_back(std::move(t));
  }
  if (dropped) *dropped = skipped;
  return out;
}

std::vector<Transform> reference_pose(const Skeleton& skeleton, const Clip& clip, float t) {
  std::vector<Transform> pose(skeleton.rest);
  std::vector<std::vector<float>> weights(skeleton.size());  // morph weights sampled, unused
  SamplingCursor cursor;
  sample_clip_reference(clip, t, Extrapolation::Clamp, cursor, pose, weights);
  return pose;
}

}  // namespace animkit::blend
