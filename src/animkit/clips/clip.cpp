#include "animkit/clips/clip.h"

#include "animkit/core/multiversion.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "animkit/core/error.h"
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
    if (!std::isfinite(times[k]))
      throw InputError(file, where, "key time " + std::to_string(k) + " is not finite");
    if (k > 0 && !(times[k] > times[k - 1]))
      throw InputError(file, where,
                       "key times are not strictly increasing at key " + std::to_string(k) + " (" +
                           std::to_string(times[k - 1]) + " then " + std::to_string(times[k]) + ")");
  }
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

// Wraps t into [s, s + d] (Loop): shared by clip_local_time and sample_clip.
static inline float wrap_time(float s, float d, float t) {
  if (!(d > 0)) return s;
  float u = std::fmod(t - s, d);
  if (u < 0) u += d;
  // t exactly at the end of a period shows the last key, not the first, so that looping
  // playback at t = end_time matches clamped playback there.
  if (u == 0 && t > s) u = d;
  return s + u;
}

float clip_local_time(const Clip& clip, float t, Extrapolation mode) {
  if (mode == Extrapolation::Clamp) return t;
  return wrap_time(clip.start_time(), clip.duration(), t);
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

static inline void normalize4(float* q) {
  const float n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (n2 > 0) {
    const float inv = 1.0f / std::sqrt(n2);
    for (int i = 0; i < 4; ++i) q[i] *= inv;
  } else {
    q[0] = q[1] = q[2] = 0;
    q[3] = 1;
  }
}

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
    case Interpolation::Step:
      return copy_key(k);
    case Interpolation::Linear:
      if (rotation) {
        const Quat q0(a[3], a[0], a[1], a[2]), q1(b[3], b[0], b[1], b[2]);
        const Quat q = curves::slerp_fast(q0, q1, s);
        out[0] = q.x(); out[1] = q.y(); out[2] = q.z(); out[3] = q.w();
      } else {
        for (int i = 0; i < w; ++i) out[i] = a[i] + s * (b[i] - a[i]);
      }
      return;
    case Interpolation::CubicSpline: {
      // glTF 2.0 Appendix C: p(s) = h00 v_k + td h10 b_k + h01 v_{k+1} + td h11 a_{k+1}.
      const float s2 = s * s, s3 = s2 * s;
      const float h00 = 2 * s3 - 3 * s2 + 1, h10 = td * (s3 - 2 * s2 + s);
      const float h01 = -2 * s3 + 3 * s2, h11 = td * (s3 - s2);
      const float* vk = a + w;       // value of key k
      const float* bk = a + 2 * w;   // out-tangent of key k
      const float* ak1 = b;          // in-tangent of key k+1
      const float* vk1 = b + w;      // value of key k+1
      for (int i = 0; i < w; ++i) out[i] = h00 * vk[i] + h10 * bk[i] + h01 * vk1[i] + h11 * ak1[i];
      if (rotation) normalize4(out);
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// sample_clip: LINEAR rotations between two keys (the bulk of a clip's work) are collected into
// batches of 16 and slerped together in SoA form, so the weights series, the blend and the
// normalisation run as 16-wide vector code (target_clones: AVX-512, AVX2, baseline). The result
// per track is the same slerp as sample_track's to float precision (same series, coefficients
// folded into constants, reciprocal square root normalisation), and it does not depend on a
// track's position in the batch, so cursor and fresh sampling agree bit for bit.


namespace {

// 64 lanes: the weights series is a chain of dependent multiply-adds, so a flush of one 16-lane
// vector would be latency bound; four independent vectors per flush keep the FMA units busy.
constexpr int kBatch = 64;

struct alignas(64) RotationBatch {
  float a[kBatch][4];  // key k (x, y, z, w), as stored in the track
  float b[kBatch][4];  // key k + 1
  float s[kBatch];     // interpolation parameter in [0, 1)
  float out[4][kBatch];
  Quat* dst[kBatch];
  int n = 0;
};

// sin(t·a)/sin(a) as a function of x = cos(a): curves::slerp_weight_series with the 9
// coefficient divisions folded into constants, c_i = t² u_i − v_i, u_i = 1/(i(2i+1)),
// v_i = i/(2i+1).
struct SeriesCoefficients {
  float u[10], v[10];
};
constexpr SeriesCoefficients make_series() {
  SeriesCoefficients c{};
  for (int i = 1; i <= 9; ++i) {
    c.u[i] = static_cast<float>(1.0 / (i * (2.0 * i + 1)));
    c.v[i] = static_cast<float>(i / (2.0 * i + 1));
  }
  return c;
}
constexpr SeriesCoefficients kSeries = make_series();

ANIMKIT_CLONES
void slerp_batch(RotationBatch& B, int m) {
  // Lanes [n, m) hold copies of lane 0's inputs (filled by the caller) and are not written;
  // m is n rounded up to a multiple of 16.
  float w0[kBatch], w1[kBatch];
  int exact = 0;
  for (int l = 0; l < m; ++l) {
    float d = B.a[l][0] * B.b[l][0] + B.a[l][1] * B.b[l][1] + B.a[l][2] * B.b[l][2] + B.a[l][3] * B.b[l][3];
    const float sign = d < 0 ? -1.0f : 1.0f;
    d = std::abs(d);
    exact |= d < 0.7f ? 1 : 0;
    const float y = d - 1.0f;
    const float t1 = B.s[l], t0 = 1.0f - t1;
    const float t02 = t0 * t0, t12 = t1 * t1;
    float acc0 = 1.0f, acc1 = 1.0f;
    for (int i = 9; i >= 1; --i) {
      acc0 = 1.0f + (t02 * kSeries.u[i] - kSeries.v[i]) * y * acc0;
      acc1 = 1.0f + (t12 * kSeries.u[i] - kSeries.v[i]) * y * acc1;
    }
    w0[l] = t0 * acc0;
    w1[l] = sign * (t1 * acc1);
  }
  alignas(64) float n2[kBatch];
  for (int l = 0; l < m; ++l) {
    for (int c = 0; c < 4; ++c) B.out[c][l] = w0[l] * B.a[l][c] + w1[l] * B.b[l][c];
    n2[l] = B.out[0][l] * B.out[0][l] + B.out[1][l] * B.out[1][l] + B.out[2][l] * B.out[2][l] +
            B.out[3][l] * B.out[3][l];
  }
  // 1/|q| through Eigen's packet sqrt: std::sqrt's errno handling keeps GCC from vectorising it.
  using Lanes = Eigen::Array<float, 16, 1>;
  for (int l = 0; l < m; l += 16) {
    Eigen::Map<Lanes, Eigen::Aligned64> n2v(n2 + l);
    n2v = n2v.sqrt().inverse();
  }
  for (int l = 0; l < m; ++l)
    for (int c = 0; c < 4; ++c) B.out[c][l] *= n2[l];
  if (!exact) return;
  // Arcs wider than ~45° between keys: the exact slerp, lane by lane.
  for (int l = 0; l < B.n; ++l) {
    const float d = B.a[l][0] * B.b[l][0] + B.a[l][1] * B.b[l][1] + B.a[l][2] * B.b[l][2] + B.a[l][3] * B.b[l][3];
    if (!(std::abs(d) < 0.7f)) continue;
    const Quat q0(B.a[l][3], B.a[l][0], B.a[l][1], B.a[l][2]), q1(B.b[l][3], B.b[l][0], B.b[l][1], B.b[l][2]);
    const Quat q = curves::slerp(q0, q1, B.s[l]);
    B.out[0][l] = q.x(); B.out[1][l] = q.y(); B.out[2][l] = q.z(); B.out[3][l] = q.w();
  }
}

void flush(RotationBatch& B) {
  if (B.n == 0) return;
  const int m = (B.n + 15) / 16 * 16;
  for (int l = B.n; l < m; ++l) {  // pad with lane 0 (finite inputs, results unused)
    for (int c = 0; c < 4; ++c) {
      B.a[l][c] = B.a[0][c];
      B.b[l][c] = B.b[0][c];
    }
    B.s[l] = B.s[0];
  }
  slerp_batch(B, m);
  for (int l = 0; l < B.n; ++l) *B.dst[l] = Quat(B.out[3][l], B.out[0][l], B.out[1][l], B.out[2][l]);
  B.n = 0;
}

}  // namespace

void sample_clip(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor,
                 std::span<Transform> locals, std::span<std::vector<float>> weights) {
  if (cursor.keys.size() != clip.tracks.size()) cursor.reset(clip);
  float u = t;
  const size_t nt = clip.tracks.size();
  const Track* tracks = clip.tracks.data();
  if (mode == Extrapolation::Loop && nt > 0) {
    // clip_local_time, with start and end found in one pass (four independent min/max chains:
    // one chain is bound by the latency of minss/maxss).
    float s0 = tracks[0].times.front(), e0 = tracks[0].times.back();
    float s1 = s0, s2 = s0, s3 = s0, e1 = e0, e2 = e0, e3 = e0;
    size_t i = 0;
    for (; i + 4 <= nt; i += 4) {
      s0 = std::min(s0, tracks[i].times.front());
      s1 = std::min(s1, tracks[i + 1].times.front());
      s2 = std::min(s2, tracks[i + 2].times.front());
      s3 = std::min(s3, tracks[i + 3].times.front());
      e0 = std::max(e0, tracks[i].times.back());
      e1 = std::max(e1, tracks[i + 1].times.back());
      e2 = std::max(e2, tracks[i + 2].times.back());
      e3 = std::max(e3, tracks[i + 3].times.back());
    }
    for (; i < nt; ++i) {
      s0 = std::min(s0, tracks[i].times.front());
      e0 = std::max(e0, tracks[i].times.back());
    }
    const float s = std::min(std::min(s0, s1), std::min(s2, s3));
    const float e = std::max(std::max(e0, e1), std::max(e2, e3));
    u = wrap_time(s, e - s, t);
  }
  RotationBatch batch;
  float buf[4];
  int* hints = cursor.keys.data();
  for (size_t i = 0; i < nt; ++i) {
    const Track& tr = tracks[i];
    assert(tr.target >= 0 && static_cast<size_t>(tr.target) < locals.size());
    Transform& x = locals[tr.target];
    // Fast path: LINEAR between two keys (strictly inside the track's range). The key is the
    // unique k with times[k] <= u < times[k+1], so checking the hint and its successor first
    // finds the same key as find_key (forward playback at 60 Hz over 30 Hz keys: always).
    const float* times = tr.times.data();
    const int n = static_cast<int>(tr.times.size());
    if (tr.interpolation == Interpolation::Linear && tr.path != TrackPath::Weights && n >= 2) {
      int k = hints[i];
      bool inside = false;
      if (static_cast<unsigned>(k) < static_cast<unsigned>(n - 1)) {
        const float a = times[k], b = times[k + 1];
        if (a <= u && u < b) {
          inside = k > 0 || u > a;  // at the very first key: the boundary path (key 0)
        } else if (b <= u && k + 2 < n && u < times[k + 2]) {
          k += 1;
          inside = true;
        }
      }
      if (!inside && u > times[0] && u < times[n - 1]) {
        k = find_key(tr.times, u, hints[i]);
        inside = true;
      }
      if (!inside) goto general;
      hints[i] = k;
      const float t0 = times[k], t1 = times[k + 1];
      const float sk = (u - t0) / (t1 - t0);
      const float* v = tr.values.data();
      if (tr.path == TrackPath::Rotation) {
        const float* a = v + 4 * static_cast<size_t>(k);
        const int l = batch.n++;
        std::memcpy(batch.a[l], a, 4 * sizeof(float));
        std::memcpy(batch.b[l], a + 4, 4 * sizeof(float));
        batch.s[l] = sk;
        batch.dst[l] = &x.rotation;
        if (batch.n == kBatch) flush(batch);
      } else {
        const float* a = v + 3 * static_cast<size_t>(k);
        const float* b = a + 3;
        const Vec3 r(a[0] + sk * (b[0] - a[0]), a[1] + sk * (b[1] - a[1]), a[2] + sk * (b[2] - a[2]));
        if (tr.path == TrackPath::Translation)
          x.translation = r;
        else
          x.scale = r;
      }
      continue;
    }
  general:
    switch (tr.path) {
      case TrackPath::Translation:
        sample_track(tr, u, hints[i], buf);
        x.translation = Vec3(buf[0], buf[1], buf[2]);
        break;
      case TrackPath::Scale:
        sample_track(tr, u, hints[i], buf);
        x.scale = Vec3(buf[0], buf[1], buf[2]);
        break;
      case TrackPath::Rotation:
        flush(batch);  // keep the order of writes when two rotation tracks drive one joint
        sample_track(tr, u, hints[i], buf);
        x.rotation = Quat(buf[3], buf[0], buf[1], buf[2]);
        break;
      case TrackPath::Weights: {
        assert(static_cast<size_t>(tr.target) < weights.size());
        std::vector<float>& wv = weights[tr.target];
        wv.resize(tr.width);
        sample_track(tr, u, hints[i], wv.data());
        break;
      }
    }
  }
  flush(batch);
}

}  // namespace animkit
