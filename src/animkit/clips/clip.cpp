#include "animkit/clips/clip.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstring>

#include "animkit/core/error.h"
#include "animkit/curves/hermite_spline.h"
#include "animkit/curves/quaternion.h"

namespace animkit {

const char* to_string(Interpolation i) {
  switch (i) {
    case Interpolation::Step: return "STEP";
    case Interpolation::Linear: return "LINEAR";
    case Interpolation::CubicSpline: return "CUBICSPLINE";
  }
  return "?";
}

const char* to_string(TrackPath p) {
  switch (p) {
    case TrackPath::Translation: return "translation";
    case TrackPath::Rotation: return "rotation";
    case TrackPath::Scale: return "scale";
    case TrackPath::Weights: return "weights";
  }
  return "?";
}

void Track::validate(const std::string& file, const std::string& where) const {
  if (times.empty()) throw InputError(file, where, "track has no keys");
  if (interpolation == Interpolation::CubicSpline && times.size() < 2)
    throw InputError(file, where, "CUBICSPLINE needs at least 2 keys, got 1");
  for (size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k])) throw InputError(file, where, "key time " + std::to_string(k) + " is not finite");
    if (k > 0 && !(times[k] > times[k - 1]))
      throw InputError(file, where,
                       "key times are not strictly increasing at key " + std::to_string(k) + " (" +
                           std::to_string(times[k - 1]) + " then " + std::to_string(times[k]) + ")");
  }
  if (path != TrackPath::Weights && width != (path == TrackPath::Rotation ? 4 : 3))
    throw InputError(file, where,
                     std::string("a ") + to_string(path) + " track has " + std::to_string(width) + " components, not " +
                         (path == TrackPath::Rotation ? "4" : "3"));
  const size_t per_key = static_cast<size_t>(width) * (interpolation == Interpolation::CubicSpline ? 3 : 1);
  if (width <= 0 || values.size() != times.size() * per_key)
    throw InputError(file, where,
                     "expected " + std::to_string(times.size() * per_key) + " output values for " +
                         std::to_string(times.size()) + " keys, got " + std::to_string(values.size()));
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw InputError(file, where, "output value " + std::to_string(i) + " is not finite");
}

float Clip::start_time() const {
  if (tracks.empty()) return 0;
  float s = tracks[0].times.front();
  for (const Track& tr : tracks) s = std::min(s, tr.times.front());
  return s;
}

float Clip::end_time() const {
  float e = 0;
  bool first = true;
  for (const Track& tr : tracks) {
    e = first ? tr.times.back() : std::max(e, tr.times.back());
    first = false;
  }
  return e;
}

namespace detail {

void normalize4(float* q) {
  const float n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (n2 > 0) {
    const float inv = 1.0f / std::sqrt(n2);
    for (int i = 0; i < 4; ++i) q[i] *= inv;
  } else {
    q[0] = q[1] = q[2] = 0;
    q[3] = 1;
  }
}

// Wraps t into [s, s + d] (Loop): shared by clip_local_time and the samplers.
float wrap_time(float s, float d, float t) {
  if (!(d > 0)) return s;
  float u = std::fmod(t - s, d);
  if (u < 0) u += d;
  // t exactly at the end of a period shows the last key, not the first, so that looping
  // playback at t = end_time matches clamped playback there.
  if (u == 0 && t > s) u = d;
  return s + u;
}
}  // namespace detail

float clip_local_time(const Clip& clip, float t, Extrapolation mode) {
  if (mode == Extrapolation::Clamp) return t;
  return detail::wrap_time(clip.start_time(), clip.duration(), t);
}

// Finds k with times[k] <= t < times[k+1], starting at the hint: forward playback moves the
// hint by at most a few keys per frame, so the linear walk is O(1) amortised; a backward jump
// or a far seek falls back to binary search.
static inline int find_key(const std::vector<float>& times, float t, int hint) {
  const int n = static_cast<int>(times.size());
  if (hint < 0 || hint >= n - 1) hint = 0;
  if (t < times[hint]) {
    return std::max(0, static_cast<int>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1);
  }
  for (int step = 0; step < 4; ++step) {
    if (hint + 1 >= n - 1 || t < times[hint + 1]) return hint;
    ++hint;
  }
  if (t < times[hint + 1]) return hint;
  const int k = static_cast<int>(std::upper_bound(times.begin() + hint, times.end(), t) - times.begin()) - 1;
  return std::min(k, n - 2);
}

using detail::normalize4;

void sample_track(const Track& track, float t, int& key_hint, float* out) {
  const int n = track.key_count();
  const int w = track.width;
  const float* v = track.values.data();
  const bool cubic = track.interpolation == Interpolation::CubicSpline;
  const int stride = cubic ? 3 * w : w;
  const int value_offset = cubic ? w : 0;
  const bool rotation = track.path == TrackPath::Rotation;

  auto copy_key = [&](int k) {
    std::copy_n(v + static_cast<size_t>(k) * stride + value_offset, w, out);
    if (rotation) normalize4(out);
  };
  if (n == 1 || t <= track.times.front()) {
    key_hint = 0;
    return copy_key(0);
  }
  if (t >= track.times.back()) {
    key_hint = n - 2;
    return copy_key(n - 1);
  }
  const int k = find_key(track.times, t, key_hint);
  key_hint = k;
  const float t0 = track.times[k], t1 = track.times[k + 1];
  const float td = t1 - t0;
  const float s = (t - t0) / td;
  const float* a = v + static_cast<size_t>(k) * stride;
  const float* b = a + stride;

  switch (track.interpolation) {
    case Interpolation::Step: return copy_key(k);
    case Interpolation::Linear:
      if (rotation) {
        // Keys are normalised first (as copy_key does), so that rough keys (0.707 literals)
        // are slerped by the angle between the rotations they stand for.
        float na[4], nb[4];
        std::copy_n(a, 4, na);
        std::copy_n(b, 4, nb);
        normalize4(na);
        normalize4(nb);
        const Quat q0(na[3], na[0], na[1], na[2]), q1(nb[3], nb[0], nb[1], nb[2]);
        const Quat q = curves::slerp_fast(q0, q1, s);
        out[0] = q.x();
        out[1] = q.y();
        out[2] = q.z();
        out[3] = q.w();
      } else {
        for (int i = 0; i < w; ++i) out[i] = a[i] + s * (b[i] - a[i]);
      }
      return;
    case Interpolation::CubicSpline: {
      // glTF 2.0 Appendix C: p(s) = h00 v_k + td h10 b_k + h01 v_{k+1} + td h11 a_{k+1}.
      const std::array<float, 4> h = curves::hermite_basis<0>(s);  // the curves module's basis
      const float h00 = h[0], h10 = td * h[1], h01 = h[2], h11 = td * h[3];
      const float* vk = a + w;      // value of key k
      const float* bk = a + 2 * w;  // out-tangent of key k
      const float* ak1 = b;         // in-tangent of key k+1
      const float* vk1 = b + w;     // value of key k+1
      for (int i = 0; i < w; ++i) out[i] = h00 * vk[i] + h10 * bk[i] + h01 * vk1[i] + h11 * ak1[i];
      if (rotation) normalize4(out);
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The reference sampler: track by track. sample_clip (clip_sampler.cpp) is the fast path.

void sample_clip_reference(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor,
                           std::span<Transform> locals, std::span<std::vector<float>> weights) {
  if (cursor.keys_.size() != clip.tracks.size()) cursor.keys_.assign(clip.tracks.size(), 0);
  const float u = clip_local_time(clip, t, mode);
  for (size_t i = 0; i < clip.tracks.size(); ++i)
    detail::apply_track(clip.tracks[i], u, cursor.keys_[i], locals, weights);
}

namespace detail {

void apply_track(const Track& tr, float u, int& hint, std::span<Transform> locals,
                 std::span<std::vector<float>> weights) {
  // A track driving a joint the pose does not have is skipped (a short pose, a clip from elsewhere).
  if (tr.path == TrackPath::Weights) {
    if (tr.target < 0 || static_cast<size_t>(tr.target) >= weights.size()) return;
    std::vector<float>& wv = weights[tr.target];
    wv.resize(tr.width);
    sample_track(tr, u, hint, wv.data());
    return;
  }
  if (tr.target < 0 || static_cast<size_t>(tr.target) >= locals.size()) return;
  if (tr.width != (tr.path == TrackPath::Rotation ? 4 : 3)) return;  // not a valid track: Track::validate refuses it
  Transform& x = locals[tr.target];
  float buf[4];
  sample_track(tr, u, hint, buf);
  switch (tr.path) {
    case TrackPath::Translation: x.translation = Vec3(buf[0], buf[1], buf[2]); break;
    case TrackPath::Scale: x.scale = Vec3(buf[0], buf[1], buf[2]); break;
    case TrackPath::Rotation: x.rotation = Quat(buf[3], buf[0], buf[1], buf[2]); break;
    case TrackPath::Weights: break;
  }
}

}  // namespace detail

}  // namespace animkit
