// sample_clip's fast path: the clip's LINEAR and STEP translation, rotation and scale tracks in
// a structure-of-arrays layout prepared once per cursor (SamplingCursor::reset), in the manner of
// ozz-animation's runtime animation and sampling job (written here from that description):
//
// * Every such track is a lane of one of two groups: rotations (4 floats) and vectors
//   (translations and scales, 3 floats). Lanes are padded to blocks of 16.
// * Track i with keys t_0 < … < t_{n-1} is seen as the key sequence K_0 … K_{n+1}:
//   K_0 = key 0 at time −FLT_MAX, K_m = key m−1 at t_{m−1} (1 ≤ m ≤ n), K_{n+1} = key n−1 at +∞.
//   At local time u the lane needs the pair (K_j, K_{j+1}) with j = #{keys with t_k ≤ u}: its
//   left key at or before u, its right key after u. Interpolating that pair with
//   s = (u − time(K_j)) / (time(K_{j+1}) − time(K_j)) gives sample_track's result in every case:
//   before the first key the pair is (key 0, key 0), from the last key on (key n−1, key n−1)
//   with s = 0, between keys k and k+1 the LINEAR interpolation, and at a key (s = 0) the key.
//   STEP lanes use s = 0: the left key.
// * The cursor holds, per lane, two slots (time and value) in SoA blocks; K_m lives in slot
//   m & 1, so bringing in a new right key overwrites only the slot of the key that dropped out
//   (the kernels tell left from right by comparing the two slot times).
// * K_{m+1} is needed as soon as u ≥ time(K_m). All the entries (K_m for m ≥ 2) of all lanes of
//   a group are sorted by that time into one stream: playing forward consumes the stream in
//   order (a few stores per key, no per-track test), and a backward or far jump repositions
//   every lane by binary search. The state depends only on u, never on the path to it.
// * The interpolation of a block of 16 lanes is pure vertical SIMD: branch-free slerp (the
//   power series of sin(t·a)/sin(a) in cos(a), with arcs wider than 45.6° split at their
//   midpoint so the series stays in its accurate range), lerp for vectors, then a transpose and
//   16 stores into the caller's Transform array — or, for a SoaPose, one vector store per
//   number where a block's 16 lanes drive 16 consecutive joints (lanes are sorted by property
//   and joint so that a clip animating every joint gives such blocks), 16 scalar stores elsewhere. An AVX-512 kernel (intrinsics) runs when the CPU
//   has it; otherwise the same arithmetic as plain loops, built for x86-64-v3 and baseline.
//
// CUBICSPLINE and morph-weight tracks are sampled track by track with sample_track.
#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>
#include <utility>

#include "animkit/clips/clip.h"
#include "animkit/core/multiversion.h"

#ifdef ANIMKIT_HAVE_AVX512_KERNELS
#include <immintrin.h>
#endif

namespace animkit {
namespace detail {

constexpr int kBlock = 16;
// Times beyond this (and local times beyond it) take the reference path: the virtual key times
// −FLT_MAX and +∞ must stay apart from every real time in float arithmetic.
constexpr float kMaxTime = 1e30f;

struct StreamEntry {
  float needed;   // consumed once the local time reaches this (time of the key before it)
  uint32_t slot;  // (m & 1) · padded + lane
  float time;     // time of the key (−FLT_MAX or +∞ for the virtual keys)
  float v[5];     // value (3 or 4 floats used)
};
static_assert(sizeof(StreamEntry) == 32);

struct Group {
  int width = 0;  // 3: translations and scales, 4: rotations
  int lanes = 0;
  int padded = 0;                  // lanes rounded up to a multiple of kBlock
  std::vector<size_t> out;         // per lane: byte offset of the field it writes from locals.data()
  std::vector<uint32_t> joint;     // per lane: the joint it drives
  std::vector<uint8_t> component;  // per lane: the SoaPose component of its first number
  std::vector<char> run;           // per block: its 16 lanes drive consecutive joints, one property
  std::vector<float> interpolate;  // per padded lane: 1 for LINEAR, 0 for STEP (multiplies s)
  std::vector<uint32_t> first;     // per lane: its first key in times (× width in values)
  std::vector<uint32_t> count;     // per lane: key count
  std::vector<float> times, values;
  std::vector<StreamEntry> stream;  // sorted by `needed` (ties: by lane)
  size_t state_offset = 0;          // where this group's slots start in SamplingCursor::state

  // SoA slot arrays in the cursor state: component c (0: time, 1..width: value) of slot k.
  size_t state_floats() const { return static_cast<size_t>(1 + width) * 2 * padded; }
};

struct PreparedClip {
  const Clip* clip = nullptr;
  const Track* tracks = nullptr;
  size_t track_count = 0;
  bool usable = true;  // false: sample_clip uses the reference sampler for this clip
  float start = 0, end = 0;
  long max_target = -1;         // largest joint index the groups write
  Group groups[2];              // 0: rotations, 1: translations and scales
  std::vector<size_t> general;  // tracks sampled with sample_track, in track order
  size_t state_floats = 0;
};

namespace {

// Time and value of the virtual key K_m of a lane (see the top of the file).
float key_time(const Group& g, int lane, long m) {
  const long n = g.count[lane];
  if (m == 0) return -FLT_MAX;
  if (m > n) return std::numeric_limits<float>::infinity();
  return g.times[g.first[lane] + m - 1];
}
const float* key_value(const Group& g, int lane, long m) {
  const long n = g.count[lane];
  const long k = std::clamp(m - 1, 0L, n - 1);
  return &g.values[(static_cast<size_t>(g.first[lane]) + k) * g.width];
}

size_t field_offset(TrackPath p) {
  const Transform x;
  const char* base = reinterpret_cast<const char*>(&x);
  switch (p) {
    case TrackPath::Rotation: return reinterpret_cast<const char*>(x.rotation.coeffs().data()) - base;
    case TrackPath::Scale: return reinterpret_cast<const char*>(x.scale.data()) - base;
    default: return reinterpret_cast<const char*>(x.translation.data()) - base;
  }
}

std::shared_ptr<const PreparedClip> prepare_clip(const Clip& clip) {
  auto P = std::make_shared<PreparedClip>();
  P->clip = &clip;
  P->tracks = clip.tracks.data();
  P->track_count = clip.tracks.size();
  P->start = clip.start_time();
  P->end = clip.end_time();
  const size_t nt = clip.tracks.size();
  // Only the last track driving a (joint, property) decides its value: earlier ones are skipped.
  std::vector<char> take(nt, 0);
  {
    std::set<std::pair<int, int>> seen;
    for (size_t i = nt; i-- > 0;)
      take[i] = seen.insert({clip.tracks[i].target, static_cast<int>(clip.tracks[i].path)}).second;
  }
  Group& rot = P->groups[0];
  Group& vec = P->groups[1];
  rot.width = 4;
  vec.width = 3;
  std::vector<size_t> fast;  // the tracks of the groups, to be sorted by property and joint
  for (size_t i = 0; i < nt; ++i) {
    if (!take[i]) continue;
    const Track& tr = clip.tracks[i];
    const bool cubic = tr.interpolation == Interpolation::CubicSpline;
    const size_t per_key = static_cast<size_t>(std::max(tr.width, 0)) * (cubic ? 3 : 1);
    bool valid = !tr.times.empty() && tr.width > 0 && tr.values.size() == tr.times.size() * per_key && tr.target >= 0;
    for (size_t k = 0; valid && k < tr.times.size(); ++k)
      valid = std::abs(tr.times[k]) <= kMaxTime && (k == 0 || tr.times[k] > tr.times[k - 1]);
    if (!valid) {  // not a valid track (Track::validate would throw): leave it all to the reference
      P->usable = false;
      return P;
    }
    const bool rotation = tr.path == TrackPath::Rotation;
    const bool fast_track = !cubic && tr.path != TrackPath::Weights && tr.width == (rotation ? 4 : 3);
    if (tr.path != TrackPath::Weights) P->max_target = std::max(P->max_target, static_cast<long>(tr.target));
    if (!fast_track) {
      P->general.push_back(i);
      continue;
    }
    fast.push_back(i);
  }
  std::stable_sort(fast.begin(), fast.end(), [&](size_t a, size_t b) {
    const Track &x = clip.tracks[a], &y = clip.tracks[b];
    return std::pair(static_cast<int>(x.path), x.target) < std::pair(static_cast<int>(y.path), y.target);
  });
  for (size_t i : fast) {
    const Track& tr = clip.tracks[i];
    const bool rotation = tr.path == TrackPath::Rotation;
    Group& g = rotation ? rot : vec;
    g.joint.push_back(static_cast<uint32_t>(tr.target));
    g.component.push_back(rotation ? SoaPose::Qx : tr.path == TrackPath::Scale ? SoaPose::Sx : SoaPose::Tx);
    g.out.push_back(static_cast<size_t>(tr.target) * sizeof(Transform) + field_offset(tr.path));
    g.interpolate.push_back(tr.interpolation == Interpolation::Linear ? 1.0f : 0.0f);
    g.first.push_back(static_cast<uint32_t>(g.times.size()));
    g.count.push_back(static_cast<uint32_t>(tr.times.size()));
    g.times.insert(g.times.end(), tr.times.begin(), tr.times.end());
    const size_t v0 = g.values.size();
    g.values.insert(g.values.end(), tr.values.begin(), tr.values.end());
    if (rotation)  // as sample_track does with every key it returns
      for (size_t k = v0; k < g.values.size(); k += 4) normalize4(&g.values[k]);
    ++g.lanes;
  }
  size_t offset = 0;
  for (Group& g : P->groups) {
    g.padded = (g.lanes + kBlock - 1) / kBlock * kBlock;
    g.interpolate.resize(g.padded, 0.0f);
    for (int b = 0; b + kBlock <= g.lanes; b += kBlock)
      g.run.push_back(g.component[b] == g.component[b + kBlock - 1] &&
                      g.joint[b + kBlock - 1] == g.joint[b] + kBlock - 1);
    g.run.resize(g.padded / kBlock, 0);
    for (int l = 0; l < g.lanes; ++l) {
      const long n = g.count[l];
      for (long m = 2; m <= n + 1; ++m) {
        StreamEntry e{};
        e.needed = key_time(g, l, m - 1);
        e.slot = static_cast<uint32_t>((m & 1) * g.padded + l);
        e.time = key_time(g, l, m);
        std::copy_n(key_value(g, l, m), g.width, e.v);
        g.stream.push_back(e);
      }
    }
    std::stable_sort(g.stream.begin(), g.stream.end(),
                     [](const StreamEntry& a, const StreamEntry& b) { return a.needed < b.needed; });
    g.state_offset = offset;
    offset += g.state_floats();
  }
  P->state_floats = offset;
  return P;
}

// Puts lane l of group g at the pair (K_j, K_{j+1}) for local time u.
void position_lane(const Group& g, float* st, int l, float u) {
  const float* t = &g.times[g.first[l]];
  const long j = std::upper_bound(t, t + g.count[l], u) - t;
  const size_t P2 = 2 * static_cast<size_t>(g.padded);
  for (long m = j; m <= j + 1; ++m) {
    const size_t slot = (m & 1) * g.padded + l;
    st[slot] = key_time(g, l, m);
    const float* v = key_value(g, l, m);
    for (int c = 0; c < g.width; ++c) st[(c + 1) * P2 + slot] = v[c];
  }
}

size_t position_group(const Group& g, float* st, float u) {
  for (int l = 0; l < g.lanes; ++l) position_lane(g, st, l, u);
  return std::upper_bound(g.stream.begin(), g.stream.end(), u,
                          [](float x, const StreamEntry& e) { return x < e.needed; }) -
         g.stream.begin();
}

template <int W>
size_t consume(const Group& g, float* st, size_t pos, float u) {
  const StreamEntry* e = g.stream.data() + pos;
  const StreamEntry* const end = g.stream.data() + g.stream.size();
  const size_t P2 = 2 * static_cast<size_t>(g.padded);
  for (; e != end && e->needed <= u; ++e) {
    float* s = st + e->slot;
    s[0] = e->time;
    s[P2] = e->v[0];
    s[2 * P2] = e->v[1];
    s[3 * P2] = e->v[2];
    if constexpr (W == 4) s[4 * P2] = e->v[3];
  }
  return e - g.stream.data();
}

// Brings group g of the cursor to local time u: forward by consuming the stream, otherwise (or
// when more than ~8 keys per lane would have to be consumed) by repositioning every lane.
void advance(const Group& g, float* st, size_t& pos, float u, bool positioned, float last) {
  if (g.lanes == 0) return;
  const size_t far = pos + 8 * static_cast<size_t>(g.lanes);
  if (!positioned || u < last || (far < g.stream.size() && g.stream[far].needed <= u)) {
    pos = position_group(g, st, u);
    return;
  }
  pos = g.width == 4 ? consume<4>(g, st, pos, u) : consume<3>(g, st, pos, u);
}

// sin(t·a)/sin(a) = t · Σ b_i y^i, y = cos(a) − 1 (curves::slerp_weight_series), Horner with
// c_i = t² u_i − v_i, u_i = 1/(i(2i+1)), v_i = i/(2i+1): accurate to float rounding for
// cos(a) ≥ 0.7 with 9 terms. At t = 0 the weight is exactly 0 and at t = 1 exactly 1 (c_1 = 0),
// so a key is reproduced exactly before the final renormalisation.
constexpr int kTerms = 9;
struct Series {
  float u[kTerms + 1], v[kTerms + 1];
};
constexpr Series make_series() {
  Series c{};
  for (int i = 1; i <= kTerms; ++i) {
    c.u[i] = static_cast<float>(1.0 / (i * (2.0 * i + 1)));
    c.v[i] = static_cast<float>(i / (2.0 * i + 1));
  }
  return c;
}
constexpr Series kSeries = make_series();
constexpr float kWideArc = 0.7f;  // |q0·q1| below this: split the arc at its midpoint

// Where the kernels write: a Transform array (aos) or a SoaPose's arrays (soa, `stride` floats
// each).
struct Output {
  char* aos = nullptr;
  float* soa = nullptr;
  size_t stride = 0;
};

// Stores the results of the block of lanes starting at b0 (o[c][l]: number c of lane l).
template <int W>
inline void store_block(const Group& g, size_t b0, const float (*o)[kBlock], const Output& out) {
  const int n = std::min<int>(kBlock, g.lanes - static_cast<int>(b0));
  if (out.aos) {
    for (int l = 0; l < n; ++l) {
      float* v = reinterpret_cast<float*>(out.aos + g.out[b0 + l]);
      for (int c = 0; c < W; ++c) v[c] = o[c][l];
    }
  } else if (g.run[b0 / kBlock]) {
    float* d = out.soa + g.component[b0] * out.stride + g.joint[b0];
    for (int c = 0; c < W; ++c) std::memcpy(d + c * out.stride, o[c], sizeof(float) * kBlock);
  } else {
    for (int l = 0; l < n; ++l) {
      float* d = out.soa + g.component[b0 + l] * out.stride + g.joint[b0 + l];
      for (int c = 0; c < W; ++c) d[c * out.stride] = o[c][l];
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Portable kernels (plain loops over 16 lanes; GCC vectorises them in the x86-64-v3 clone).

using Lanes = Eigen::Array<float, kBlock, 1>;

ANIMKIT_CLONES
void rotations_portable(const Group& g, const float* st, float u, const Output& out) {
  const size_t P = g.padded, P2 = 2 * P;
  alignas(64) float o[4][kBlock];
  float *ox = o[0], *oy = o[1], *oz = o[2], *ow = o[3];
  for (size_t b0 = 0; b0 < P; b0 += kBlock) {
    alignas(64) float a[4][kBlock], b[4][kBlock], s[kBlock], n2[kBlock];
    for (int l = 0; l < kBlock; ++l) {
      const size_t i = b0 + l;
      const float t0 = st[i], t1 = st[P + i];
      const bool left0 = t0 < t1;
      const float tl = left0 ? t0 : t1, tr = left0 ? t1 : t0;
      s[l] = (u - tl) / (tr - tl) * g.interpolate[i];
      for (int c = 0; c < 4; ++c) {
        const float v0 = st[(c + 1) * P2 + i], v1 = st[(c + 1) * P2 + P + i];
        a[c][l] = left0 ? v0 : v1;
        b[c][l] = left0 ? v1 : v0;
      }
    }
    // Shorter arc, and the midpoint of each arc (used where the arc is wide).
    alignas(64) float d[kBlock], m[4][kBlock];
    for (int l = 0; l < kBlock; ++l) {
      float dot = a[0][l] * b[0][l] + a[1][l] * b[1][l] + a[2][l] * b[2][l] + a[3][l] * b[3][l];
      const float sign = dot < 0 ? -1.0f : 1.0f;
      for (int c = 0; c < 4; ++c) b[c][l] *= sign;
      d[l] = dot * sign;
      for (int c = 0; c < 4; ++c) m[c][l] = a[c][l] + b[c][l];
      n2[l] = m[0][l] * m[0][l] + m[1][l] * m[1][l] + m[2][l] * m[2][l] + m[3][l] * m[3][l];
    }
    Eigen::Map<Lanes, Eigen::Aligned64> n2v(n2);
    n2v = n2v.sqrt().inverse();  // 1/|a + b| (≥ 1/2 for unit keys on the shorter arc)
    alignas(64) float w0[kBlock], w1[kBlock];
    for (int l = 0; l < kBlock; ++l) {
      const bool wide = d[l] < kWideArc, second = s[l] >= 0.5f;
      const float r = n2[l];
      float x = d[l], t = s[l];
      if (wide) {
        // cos of half the arc is |a + b| / 2; the half arc from a to m or from m to b.
        x = 0.5f / r;
        t = second ? 2 * t - 1 : 2 * t;
        for (int c = 0; c < 4; ++c) {
          const float mc = m[c][l] * r;
          if (second)
            a[c][l] = mc;
          else
            b[c][l] = mc;
        }
      }
      const float y = x - 1.0f;
      const float t1 = t, t0 = 1.0f - t;
      const float t02 = t0 * t0, t12 = t1 * t1;
      float acc0 = 1.0f, acc1 = 1.0f;
      for (int k = kTerms; k >= 1; --k) {
        acc0 = 1.0f + (t02 * kSeries.u[k] - kSeries.v[k]) * y * acc0;
        acc1 = 1.0f + (t12 * kSeries.u[k] - kSeries.v[k]) * y * acc1;
      }
      w0[l] = t0 * acc0;
      w1[l] = t1 * acc1;
    }
    for (int l = 0; l < kBlock; ++l) {
      ox[l] = w0[l] * a[0][l] + w1[l] * b[0][l];
      oy[l] = w0[l] * a[1][l] + w1[l] * b[1][l];
      oz[l] = w0[l] * a[2][l] + w1[l] * b[2][l];
      ow[l] = w0[l] * a[3][l] + w1[l] * b[3][l];
      n2[l] = ox[l] * ox[l] + oy[l] * oy[l] + oz[l] * oz[l] + ow[l] * ow[l];
    }
    n2v = n2v.sqrt().inverse();
    for (int c = 0; c < 4; ++c)
      for (int l = 0; l < kBlock; ++l) o[c][l] *= n2[l];
    store_block<4>(g, b0, o, out);
  }
}

ANIMKIT_CLONES
void vectors_portable(const Group& g, const float* st, float u, const Output& out) {
  const size_t P = g.padded, P2 = 2 * P;
  for (size_t b0 = 0; b0 < P; b0 += kBlock) {
    alignas(64) float o[3][kBlock];
    for (int l = 0; l < kBlock; ++l) {
      const size_t i = b0 + l;
      const float t0 = st[i], t1 = st[P + i];
      const bool left0 = t0 < t1;
      const float tl = left0 ? t0 : t1, tr = left0 ? t1 : t0;
      const float s = (u - tl) / (tr - tl) * g.interpolate[i];
      for (int c = 0; c < 3; ++c) {
        const float v0 = st[(c + 1) * P2 + i], v1 = st[(c + 1) * P2 + P + i];
        const float a = left0 ? v0 : v1, b = left0 ? v1 : v0;
        o[c][l] = a + s * (b - a);
      }
    }
    store_block<3>(g, b0, o, out);
  }
}

// ---------------------------------------------------------------------------------------------
// AVX-512 kernels: the same arithmetic, 16 lanes per zmm, results transposed in registers.

#ifdef ANIMKIT_HAVE_AVX512_KERNELS
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#define ANIMKIT_AVX512_INLINE ANIMKIT_TARGET_AVX512 __attribute__((always_inline)) inline

// 4 × 16 lanes (x, y, z, w) → 16 quadruples: r[j] holds lanes j, j+4, j+8, j+12 in its four
// 128-bit parts.
ANIMKIT_AVX512_INLINE void transpose4x16(__m512 x, __m512 y, __m512 z, __m512 w, __m512 r[4]) {
  const __m512 xy_lo = _mm512_unpacklo_ps(x, y), xy_hi = _mm512_unpackhi_ps(x, y);
  const __m512 zw_lo = _mm512_unpacklo_ps(z, w), zw_hi = _mm512_unpackhi_ps(z, w);
  r[0] = _mm512_shuffle_ps(xy_lo, zw_lo, 0x44);
  r[1] = _mm512_shuffle_ps(xy_lo, zw_lo, 0xEE);
  r[2] = _mm512_shuffle_ps(xy_hi, zw_hi, 0x44);
  r[3] = _mm512_shuffle_ps(xy_hi, zw_hi, 0xEE);
}

template <int W>
ANIMKIT_AVX512_INLINE void store_lanes(const __m512 r[4], char* base, const size_t* out, int n) {
  __m128 q[16];
  for (int j = 0; j < 4; ++j) {
    q[j] = _mm512_castps512_ps128(r[j]);
    q[4 + j] = _mm512_extractf32x4_ps(r[j], 1);
    q[8 + j] = _mm512_extractf32x4_ps(r[j], 2);
    q[12 + j] = _mm512_extractf32x4_ps(r[j], 3);
  }
  for (int l = 0; l < n; ++l) {
    float* p = reinterpret_cast<float*>(base + out[l]);
    if constexpr (W == 4)
      _mm_storeu_ps(p, q[l]);
    else
      _mm_mask_storeu_ps(p, 0x7, q[l]);
  }
}

// The results of a block (o[c]: number c of 16 lanes) into the output: transposed into a
// Transform array, stored whole into a SoaPose where the lanes are consecutive joints.
template <int W>
ANIMKIT_AVX512_INLINE void store_block_avx512(const Group& g, size_t i, __m512* o, const Output& out) {
  if (out.aos) {
    __m512 q[4];
    transpose4x16(o[0], o[1], o[2], W == 4 ? o[3] : _mm512_setzero_ps(), q);
    store_lanes<W>(q, out.aos, g.out.data() + i, std::min<int>(kBlock, g.lanes - static_cast<int>(i)));
  } else if (g.run[i / kBlock]) {
    float* d = out.soa + g.component[i] * out.stride + g.joint[i];
    for (int c = 0; c < W; ++c) _mm512_storeu_ps(d + c * out.stride, o[c]);
  } else {
    alignas(64) float r[W][kBlock];
    for (int c = 0; c < W; ++c) _mm512_store_ps(r[c], o[c]);
    store_block<W>(g, i, r, out);
  }
}

// Left/right key times of 16 lanes and the interpolation parameter.
ANIMKIT_AVX512_INLINE __mmask16 pair_params(const float* st, size_t P, size_t i, const float* interp, __m512 U,
                                            __m512& s) {
  const __m512 t0 = _mm512_loadu_ps(st + i), t1 = _mm512_loadu_ps(st + P + i);
  const __mmask16 left0 = _mm512_cmp_ps_mask(t0, t1, _CMP_LT_OQ);
  const __m512 tl = _mm512_mask_blend_ps(left0, t1, t0), tr = _mm512_mask_blend_ps(left0, t0, t1);
  s = _mm512_mul_ps(_mm512_div_ps(_mm512_sub_ps(U, tl), _mm512_sub_ps(tr, tl)), _mm512_loadu_ps(interp + i));
  return left0;
}

ANIMKIT_TARGET_AVX512
void rotations_avx512(const Group& g, const float* st, float u, const Output& out) {
  const size_t P = g.padded, P2 = 2 * P;
  const __m512 U = _mm512_set1_ps(u), one = _mm512_set1_ps(1.0f), half = _mm512_set1_ps(0.5f);
  const __m512 sign_bit = _mm512_set1_ps(-0.0f);
  for (size_t i = 0; i < P; i += kBlock) {
    __m512 s;
    const __mmask16 left0 = pair_params(st, P, i, g.interpolate.data(), U, s);
    __m512 a[4], b[4];
    for (int c = 0; c < 4; ++c) {
      const __m512 v0 = _mm512_loadu_ps(st + (c + 1) * P2 + i), v1 = _mm512_loadu_ps(st + (c + 1) * P2 + P + i);
      a[c] = _mm512_mask_blend_ps(left0, v1, v0);
      b[c] = _mm512_mask_blend_ps(left0, v0, v1);
    }
    // Shorter arc: flip b where a·b < 0 (xor of the dot's sign bit).
    __m512 dot = _mm512_mul_ps(a[0], b[0]);
    dot = _mm512_fmadd_ps(a[1], b[1], dot);
    dot = _mm512_fmadd_ps(a[2], b[2], dot);
    dot = _mm512_fmadd_ps(a[3], b[3], dot);
    const __m512 flip = _mm512_and_ps(dot, sign_bit);
    for (int c = 0; c < 4; ++c) b[c] = _mm512_xor_ps(b[c], flip);
    __m512 x = _mm512_xor_ps(dot, flip);  // |a·b|
    // Wide arcs: the half arc (a, m) or (m, b), m = (a + b)/|a + b|, cos(half) = |a + b|/2.
    const __mmask16 wide = _mm512_cmp_ps_mask(x, _mm512_set1_ps(kWideArc), _CMP_LT_OQ);
    if (wide) {
      __m512 m[4];
      for (int c = 0; c < 4; ++c) m[c] = _mm512_add_ps(a[c], b[c]);
      __m512 n2 = _mm512_mul_ps(m[0], m[0]);
      n2 = _mm512_fmadd_ps(m[1], m[1], n2);
      n2 = _mm512_fmadd_ps(m[2], m[2], n2);
      n2 = _mm512_fmadd_ps(m[3], m[3], n2);
      const __m512 len = _mm512_sqrt_ps(n2);
      const __m512 r = _mm512_div_ps(one, len);
      const __mmask16 second = _mm512_mask_cmp_ps_mask(wide, s, half, _CMP_GE_OQ);
      const __mmask16 first = wide & ~second;
      for (int c = 0; c < 4; ++c) {
        const __m512 mc = _mm512_mul_ps(m[c], r);
        a[c] = _mm512_mask_mov_ps(a[c], second, mc);
        b[c] = _mm512_mask_mov_ps(b[c], first, mc);
      }
      x = _mm512_mask_mul_ps(x, wide, len, half);
      const __m512 s2 = _mm512_add_ps(s, s);
      s = _mm512_mask_mov_ps(s, first, s2);
      s = _mm512_mask_sub_ps(s, second, s2, one);
    }
    const __m512 y = _mm512_sub_ps(x, one);
    const __m512 t1 = s, t0 = _mm512_sub_ps(one, s);
    const __m512 t02 = _mm512_mul_ps(t0, t0), t12 = _mm512_mul_ps(t1, t1);
    __m512 acc0 = one, acc1 = one;
    for (int k = kTerms; k >= 1; --k) {
      const __m512 uk = _mm512_set1_ps(kSeries.u[k]), vk = _mm512_set1_ps(kSeries.v[k]);
      const __m512 c0 = _mm512_mul_ps(_mm512_fmsub_ps(t02, uk, vk), y);
      const __m512 c1 = _mm512_mul_ps(_mm512_fmsub_ps(t12, uk, vk), y);
      acc0 = _mm512_fmadd_ps(c0, acc0, one);
      acc1 = _mm512_fmadd_ps(c1, acc1, one);
    }
    const __m512 w0 = _mm512_mul_ps(t0, acc0), w1 = _mm512_mul_ps(t1, acc1);
    __m512 o[4];
    for (int c = 0; c < 4; ++c) o[c] = _mm512_fmadd_ps(w0, a[c], _mm512_mul_ps(w1, b[c]));
    __m512 n2 = _mm512_mul_ps(o[0], o[0]);
    n2 = _mm512_fmadd_ps(o[1], o[1], n2);
    n2 = _mm512_fmadd_ps(o[2], o[2], n2);
    n2 = _mm512_fmadd_ps(o[3], o[3], n2);
    const __m512 r = _mm512_div_ps(one, _mm512_sqrt_ps(n2));
    for (int c = 0; c < 4; ++c) o[c] = _mm512_mul_ps(o[c], r);
    store_block_avx512<4>(g, i, o, out);
  }
}

ANIMKIT_TARGET_AVX512
void vectors_avx512(const Group& g, const float* st, float u, const Output& out) {
  const size_t P = g.padded, P2 = 2 * P;
  const __m512 U = _mm512_set1_ps(u);
  for (size_t i = 0; i < P; i += kBlock) {
    __m512 s;
    const __mmask16 left0 = pair_params(st, P, i, g.interpolate.data(), U, s);
    __m512 o[3];
    for (int c = 0; c < 3; ++c) {
      const __m512 v0 = _mm512_loadu_ps(st + (c + 1) * P2 + i), v1 = _mm512_loadu_ps(st + (c + 1) * P2 + P + i);
      const __m512 a = _mm512_mask_blend_ps(left0, v1, v0), b = _mm512_mask_blend_ps(left0, v0, v1);
      o[c] = _mm512_fmadd_ps(s, _mm512_sub_ps(b, a), a);
    }
    store_block_avx512<3>(g, i, o, out);
  }
}

#undef ANIMKIT_AVX512_INLINE
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ANIMKIT_HAVE_AVX512_KERNELS

bool use_avx512() {
#ifdef ANIMKIT_HAVE_AVX512_KERNELS
  return cpu_has_avx512();
#else
  return false;
#endif
}

// The interpolation of the groups: the AVX-512 kernels when asked for and the CPU has them, else
// the portable ones.
void interpolate_groups(const PreparedClip& P, const float* state, float u, const Output& base, bool avx512) {
  const Group& rot = P.groups[0];
  const Group& vec = P.groups[1];
#ifdef ANIMKIT_HAVE_AVX512_KERNELS
  if (avx512 && use_avx512()) {
    if (rot.lanes) rotations_avx512(rot, state + rot.state_offset, u, base);
    if (vec.lanes) vectors_avx512(vec, state + vec.state_offset, u, base);
    return;
  }
#endif
  if (rot.lanes) rotations_portable(rot, state + rot.state_offset, u, base);
  if (vec.lanes) vectors_portable(vec, state + vec.state_offset, u, base);
}

}  // namespace

bool sampler_uses_avx512() { return use_avx512(); }

namespace {
// Brings both groups of a cursor's state to local time u.
void advance_groups(const PreparedClip& P, float* st, size_t* stream_pos, bool& positioned, float& last_time, float u) {
  for (int gi = 0; gi < 2; ++gi) {
    const Group& g = P.groups[gi];
    advance(g, st + g.state_offset, stream_pos[gi], u, positioned, last_time);
  }
  positioned = true;
  last_time = u;
}

bool prepared_for(const PreparedClip* P, const Clip& clip) {
  return P && P->clip == &clip && P->tracks == clip.tracks.data() && P->track_count == clip.tracks.size();
}

float local_time(const PreparedClip& P, float t, Extrapolation mode) {
  return mode == Extrapolation::Loop && P.track_count > 0 ? wrap_time(P.start, P.end - P.start, t) : t;
}

// A track of `general` into a SoaPose (apply_track's rule).
void apply_track_soa(const Track& tr, float u, int& hint, SoaPose& locals, std::span<std::vector<float>> weights) {
  if (tr.path == TrackPath::Weights) {
    apply_track(tr, u, hint, {}, weights);
    return;
  }
  if (tr.width != (tr.path == TrackPath::Rotation ? 4 : 3)) return;  // not a valid track: Track::validate refuses it
  float buf[4];
  sample_track(tr, u, hint, buf);
  const auto first = tr.path == TrackPath::Rotation ? SoaPose::Qx : tr.path == TrackPath::Scale ? SoaPose::Sx : SoaPose::Tx;
  const int n = tr.path == TrackPath::Rotation ? 4 : 3;
  for (int c = 0; c < n; ++c) locals[static_cast<SoaPose::Component>(first + c)][tr.target] = buf[c];
}
}  // namespace

void sample_prepared(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, std::span<Transform> locals,
                     std::span<std::vector<float>> weights, bool avx512) {
  if (!prepared_for(cursor.prepared_.get(), clip)) cursor.reset(clip);
  const PreparedClip* P = cursor.prepared_.get();
  const float u = local_time(*P, t, mode);
  if (!P->usable || !(std::abs(u) <= kMaxTime) || P->max_target >= static_cast<long>(locals.size())) {
    sample_clip_reference(clip, t, mode, cursor, locals, weights);
    return;
  }
  float* st = cursor.state_.data();
  advance_groups(*P, st, cursor.stream_pos_, cursor.positioned_, cursor.last_time_, u);
  interpolate_groups(*P, st, u, Output{reinterpret_cast<char*>(locals.data())}, avx512);

  if (cursor.keys_.size() != clip.tracks.size()) cursor.keys_.assign(clip.tracks.size(), 0);
  for (size_t i : P->general) apply_track(clip.tracks[i], u, cursor.keys_[i], locals, weights);
}

void sample_prepared(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, SoaPose& locals,
                     std::span<std::vector<float>> weights, bool avx512) {
  if (!prepared_for(cursor.prepared_.get(), clip)) cursor.reset(clip);
  const PreparedClip* P = cursor.prepared_.get();
  const float u = local_time(*P, t, mode);
  if (!P->usable || !(std::abs(u) <= kMaxTime) || P->max_target >= static_cast<long>(locals.joints())) {
    // Rare (a clip Track::validate refuses, times beyond 1e30, a pose too short): through Transforms.
    std::vector<Transform> aos(locals.joints());
    from_soa(locals, aos);
    sample_clip_reference(clip, t, mode, cursor, aos, weights);
    to_soa(aos, locals);
    return;
  }
  float* st = cursor.state_.data();
  advance_groups(*P, st, cursor.stream_pos_, cursor.positioned_, cursor.last_time_, u);
  interpolate_groups(*P, st, u, Output{nullptr, locals[SoaPose::Tx], locals.stride()}, avx512);

  if (cursor.keys_.size() != clip.tracks.size()) cursor.keys_.assign(clip.tracks.size(), 0);
  for (size_t i : P->general) apply_track_soa(clip.tracks[i], u, cursor.keys_[i], locals, weights);
}

}  // namespace detail

void SamplingCursor::reset(const Clip& clip) {
  keys_.assign(clip.tracks.size(), 0);
  prepared_ = detail::prepare_clip(clip);
  state_.assign(prepared_->state_floats, 0.0f);
  // Padding lanes: finite keys at times 0 and 1 (their results are never stored).
  for (const detail::Group& g : prepared_->groups) {
    float* st = state_.data() + g.state_offset;
    const size_t P = g.padded;
    for (size_t l = 0; l < P; ++l) {
      st[l] = 0;
      st[P + l] = 1;
      if (g.width == 4) st[4 * 2 * P + l] = st[4 * 2 * P + P + l] = 1;  // w = 1
    }
  }
  stream_pos_[0] = stream_pos_[1] = 0;
  last_time_ = 0;
  positioned_ = false;
}

void sample_clip(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, std::span<Transform> locals,
                 std::span<std::vector<float>> weights) {
  detail::sample_prepared(clip, t, mode, cursor, locals, weights, true);
}

void sample_clip(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, SoaPose& locals,
                 std::span<std::vector<float>> weights) {
  detail::sample_prepared(clip, t, mode, cursor, locals, weights, true);
}

}  // namespace animkit
