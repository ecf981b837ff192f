#include "animkit/blend/blending_job.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "animkit/core/multiversion.h"

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace animkit::blend {

namespace {
bool finite_nonnegative(float w) { return std::isfinite(w) && w >= 0; }

bool valid_layer(const BlendingLayer& l, size_t n) {
  if (l.pose.size() != n || !finite_nonnegative(l.weight)) return false;
  if (!l.joint_weights.empty()) {
    if (l.joint_weights.size() != n) return false;
    for (float w : l.joint_weights)
      if (!finite_nonnegative(w)) return false;
  }
  return true;
}

float joint_weight(const BlendingLayer& l, size_t j) {
  return l.joint_weights.empty() ? l.weight : l.weight * l.joint_weights[j];
}

// Quaternions as x, y, z, w in float, Eigen's storage order.
inline float dot4(const Quat& a, const Quat& b) {
  return a.x() * b.x() + a.y() * b.y() + a.z() * b.z() + a.w() * b.w();
}

// slerp(a, b, t) along the shorter arc (three.js's Quaternion.slerpFlat: linear, then
// normalised, when the two are nearly equal).
Quat slerp_short(const Quat& a, Quat b, float t) {
  float c = dot4(a, b);
  if (c < 0) {
    b.coeffs() = -b.coeffs();
    c = -c;
  }
  float s0 = 1 - t, s1 = t;
  const float sq = 1 - c * c;
  if (sq > 1.1920929e-07f) {
    const float s = std::sqrt(sq), angle = std::atan2(s, c);
    s0 = std::sin(s0 * angle) / s;
    s1 = std::sin(s1 * angle) / s;
  }
  Quat r;
  r.coeffs() = s0 * a.coeffs() + s1 * b.coeffs();
  if (!(sq > 1.1920929e-07f)) r.normalize();
  return r;
}

Quat normalized_or_identity(const Quat& q) {
  const float n2 = q.coeffs().squaredNorm();
  if (!(n2 > 1e-30f) || !std::isfinite(n2)) return Quat::Identity();
  Quat r;
  r.coeffs() = q.coeffs() / std::sqrt(n2);
  return r;
}

// The nlerp blend works on the poses as flat floats: a Transform is 48 bytes, three groups of
// four floats (translation + padding, rotation x y z w, scale + padding), so each joint is
// three 4-wide multiply-adds, the rotation's weight signed by its hemisphere. GCC's vector
// extension keeps that portable; the clones give AVX2 and AVX-512 encodings where they exist.
static_assert(sizeof(Transform) == 48 && offsetof(Transform, rotation) == 16 && offsetof(Transform, scale) == 32,
              "the blending kernels read a Transform as three groups of four floats");
typedef float v4 __attribute__((vector_size(16)));
inline v4 load4(const float* p) {
  v4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store4(float* p, v4 v) { std::memcpy(p, &v, sizeof v); }
inline float hsum(v4 v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// 1/√x for four lanes (estimate + Newton step).
inline v4 inverse_sqrt4(v4 x) {
#if defined(__SSE__) || defined(__x86_64__)
  const v4 y = reinterpret_cast<v4>(_mm_rsqrt_ps(reinterpret_cast<__m128>(x)));
  return y * (1.5f - 0.5f * x * y * y);
#else
  v4 r;
  for (int k = 0; k < 4; ++k) r[k] = 1 / std::sqrt(x[k]);
  return r;
#endif
}


typedef int i4 __attribute__((vector_size(16)));
// Whether four squared norms are all usable (neither ~0 nor huge nor NaN), in one test.
inline bool all_normal(v4 n2) {
  const i4 ok = (n2 > 1e-30f) & (n2 < 1e30f);
#if defined(__SSE__) || defined(__x86_64__)
  return _mm_movemask_ps(reinterpret_cast<__m128>(ok)) == 15;
#else
  return ok[0] && ok[1] && ok[2] && ok[3];
#endif
}

// The four dot products a[k]·b[k] as one vector (a 4×4 transpose folded into the sums).
inline v4 dot4x4(const v4* a, const v4* b) {
  const v4 p0 = a[0] * b[0], p1 = a[1] * b[1], p2 = a[2] * b[2], p3 = a[3] * b[3];
  const v4 s01 = __builtin_shufflevector(p0, p1, 0, 1, 4, 5) + __builtin_shufflevector(p0, p1, 2, 3, 6, 7);
  const v4 s23 = __builtin_shufflevector(p2, p3, 0, 1, 4, 5) + __builtin_shufflevector(p2, p3, 2, 3, 6, 7);
  return __builtin_shufflevector(s01, s23, 0, 2, 4, 6) + __builtin_shufflevector(s01, s23, 1, 3, 5, 7);
}

// `weight` for each of four joints, negated where q[k] lies in the other hemisphere from
// ref[k] (so that adding weight · q[k] turns ref[k] the short way).
inline v4 hemisphere_weights(const v4* ref, const v4* q, float weight) {
  const v4 w = {weight, weight, weight, weight};
  return dot4x4(ref, q) < 0 ? -w : w;
}

// out = w · in (the first layer), or out += w · in with the rotation on out's hemisphere; with
// a mask, w is per joint and added into acc. Four joints at a time (their hemisphere tests as
// one vector), the rest one by one.
ANIMKIT_CLONES void accumulate(float* __restrict out, const float* __restrict in, size_t n, float weight,
                               const float* __restrict mask, float* __restrict acc, bool first) {
  size_t j = 0;
  if (!mask && !first) {
    for (; j + 4 <= n; j += 4, out += 48, in += 48) {
      v4 oq[4], q[4];
      for (int k = 0; k < 4; ++k) oq[k] = load4(out + 12 * k + 4), q[k] = load4(in + 12 * k + 4);
      const v4 sw = hemisphere_weights(oq, q, weight);
      for (int k = 0; k < 4; ++k) {
        store4(out + 12 * k, load4(out + 12 * k) + weight * load4(in + 12 * k));
        store4(out + 12 * k + 4, oq[k] + sw[k] * q[k]);
        store4(out + 12 * k + 8, load4(out + 12 * k + 8) + weight * load4(in + 12 * k + 8));
      }
    }
  }
  for (; j < n; ++j, out += 12, in += 12) {
    const float w = mask ? weight * mask[j] : weight;
    const v4 t = load4(in), q = load4(in + 4), s = load4(in + 8);
    if (first) {
      store4(out, w * t);
      store4(out + 4, w * q);
      store4(out + 8, w * s);
    } else {
      const v4 oq = load4(out + 4);
      const float sw = hsum(oq * q) < 0 ? -w : w;
      store4(out, load4(out) + w * t);
      store4(out + 4, oq + sw * q);
      store4(out + 8, load4(out + 8) + w * s);
    }
    if (mask) acc[j] = first ? w : acc[j] + w;
  }
}

// The last layer and the normalisation in one pass, when there are no masks and the total is
// over the threshold (so no rest pose): out = (out + w · in) / total with the rotation
// normalised, four joints at a time. Returns how many joints it did (the rest fall to
// accumulate() and finish()).
ANIMKIT_CLONES size_t accumulate_and_finish(float* __restrict out, const float* __restrict in, size_t n, float weight,
                                            float inv_total) {
  size_t j = 0;
  for (; j + 4 <= n; j += 4, out += 48, in += 48) {
    v4 oq[4], q[4];
    for (int k = 0; k < 4; ++k) oq[k] = load4(out + 12 * k + 4), q[k] = load4(in + 12 * k + 4);
    const v4 sw = hemisphere_weights(oq, q, weight);
    for (int k = 0; k < 4; ++k) q[k] = oq[k] + sw[k] * q[k];
    const v4 n2 = dot4x4(q, q);
    if (!all_normal(n2))
      break;
    const v4 inv = inverse_sqrt4(n2);
    for (int k = 0; k < 4; ++k) {
      store4(out + 12 * k, inv_total * (load4(out + 12 * k) + weight * load4(in + 12 * k)));
      store4(out + 12 * k + 4, inv[k] * q[k]);
      store4(out + 12 * k + 8, inv_total * (load4(out + 12 * k + 8) + weight * load4(in + 12 * k + 8)));
    }
  }
  return j;
}

// 1/√x to float precision: the SSE estimate refined by one Newton step (relative error about
// 1e-7) where there is SSE, the division elsewhere.
inline float inverse_sqrt(float x) {
#if defined(__SSE__) || defined(__x86_64__)
  const float y = _mm_cvtss_f32(_mm_rsqrt_ss(_mm_set_ss(x)));
  return y * (1.5f - 0.5f * x * y * y);
#else
  return 1 / std::sqrt(x);
#endif
}

// The common case: no masks and a total over the threshold, so no rest pose; four joints'
// rotations normalised at once (their squared norms transposed into one vector).
ANIMKIT_CLONES size_t finish_full(float* __restrict out, size_t n, float inv_total) {
  size_t j = 0;
  for (; j + 4 <= n; j += 4, out += 48) {
    v4 q[4];
    for (int k = 0; k < 4; ++k) q[k] = load4(out + 12 * k + 4);
    const v4 n2 = dot4x4(q, q);
    if (!all_normal(n2))
      break;  // a degenerate one: the general loop takes these four on
    const v4 inv = inverse_sqrt4(n2);
    for (int k = 0; k < 4; ++k) {
      store4(out + 12 * k, inv_total * load4(out + 12 * k));
      store4(out + 12 * k + 4, inv[k] * q[k]);
      store4(out + 12 * k + 8, inv_total * load4(out + 12 * k + 8));
    }
  }
  return j;
}

// The rest pose fills the remainder under the threshold, then everything is normalised.
ANIMKIT_CLONES void finish(float* __restrict out, const float* __restrict rest, size_t n, const float* __restrict acc,
                           float total, float threshold) {
  const float inv_total = 1 / std::max(total, threshold);
  const size_t first = !acc && total >= threshold ? finish_full(out, n, inv_total) : 0;
  out += 12 * first;
  rest += 12 * first;
  for (size_t j = first; j < n; ++j, out += 12, rest += 12) {
    const float a = acc ? acc[j] : total;
    v4 t = load4(out), q = load4(out + 4), s = load4(out + 8);
    if (a < threshold) {
      const float w = threshold - a;
      const v4 rq = load4(rest + 4);
      const float sw = hsum(q * rq) < 0 ? -w : w;
      t += w * load4(rest);
      q += sw * rq;
      s += w * load4(rest + 8);
    }
    const float iw = acc ? 1 / std::max(a, threshold) : inv_total;
    store4(out, iw * t);
    store4(out + 8, iw * s);
    const float n2 = hsum(q * q);
    if (n2 > 1e-30f && n2 < 1e30f) {
      store4(out + 4, inverse_sqrt(n2) * q);
    } else {
      const v4 identity = {0, 0, 0, 1};
      store4(out + 4, identity);
    }
  }
}

// The first two layers in one pass (no masks): out = wa · a + wb · b, b's rotations on a's
// hemisphere; with `normalize` (exactly two layers, total over the threshold) also divided by
// the total and the rotations normalised, so that a two-layer blend reads each input once and
// writes once.
ANIMKIT_CLONES void blend_pair(float* __restrict out, const float* __restrict a, float wa, const float* __restrict b,
                               float wb, size_t n, bool normalize, float inv_total) {
  // Normalising, the weights may as well be divided by the total first (the rotations are
  // normalised anyway).
  if (normalize) wa *= inv_total, wb *= inv_total;
  size_t j = 0;
  for (; j + 4 <= n; j += 4, out += 48, a += 48, b += 48) {
    v4 qa[4], qb[4], q[4];
    for (int k = 0; k < 4; ++k) qa[k] = load4(a + 12 * k + 4), qb[k] = load4(b + 12 * k + 4);
    const v4 sw = hemisphere_weights(qa, qb, wb);
    for (int k = 0; k < 4; ++k) q[k] = wa * qa[k] + sw[k] * qb[k];
    v4 inv = {1, 1, 1, 1};
    if (normalize) {
      const v4 n2 = dot4x4(q, q);
      if (!all_normal(n2))
        break;
      inv = inverse_sqrt4(n2);
    }
    for (int k = 0; k < 4; ++k) {
      store4(out + 12 * k, wa * load4(a + 12 * k) + wb * load4(b + 12 * k));
      store4(out + 12 * k + 4, inv[k] * q[k]);
      store4(out + 12 * k + 8, wa * load4(a + 12 * k + 8) + wb * load4(b + 12 * k + 8));
    }
  }
  for (; j < n; ++j, out += 12, a += 12, b += 12) {
    const v4 qa = load4(a + 4), qb = load4(b + 4);
    const float swb = hsum(qa * qb) < 0 ? -wb : wb;
    v4 q = wa * qa + swb * qb;
    if (normalize) {
      const float n2 = hsum(q * q);
      if (n2 > 1e-30f && n2 < 1e30f) {
        q = inverse_sqrt(n2) * q;
      } else {
        q = v4{0, 0, 0, 1};
      }
    }
    store4(out, wa * load4(a) + wb * load4(b));
    store4(out + 4, q);
    store4(out + 8, wa * load4(a + 8) + wb * load4(b + 8));
  }
}

void run_nlerp(const BlendingJob& job, std::vector<float>& acc) {
  const size_t n = job.rest.size();
  float* out = reinterpret_cast<float*>(job.output.data());
  bool masked = false;
  for (const BlendingLayer& l : job.layers) masked = masked || (l.weight > 0 && !l.joint_weights.empty());
  float total = 0;
  size_t last = job.layers.size();
  for (size_t i = 0; i < job.layers.size(); ++i)
    if (job.layers[i].weight > 0) total += job.layers[i].weight, last = i;
  if (last == job.layers.size()) {  // no layer with weight: all rest
    std::copy(job.rest.begin(), job.rest.end(), job.output.begin());
    return;
  }
  bool first = true;
  size_t start = 0;
  if (!masked) {
    // The first two weighted layers in one pass (and, if they are all, the normalisation too).
    size_t i0 = 0;
    while (job.layers[i0].weight <= 0) ++i0;
    size_t i1 = i0 + 1;
    while (i1 <= last && job.layers[i1].weight <= 0) ++i1;
    if (i1 <= last) {
      const bool only = i1 == last && total >= job.threshold;
      blend_pair(out, reinterpret_cast<const float*>(job.layers[i0].pose.data()), job.layers[i0].weight,
                 reinterpret_cast<const float*>(job.layers[i1].pose.data()), job.layers[i1].weight, n, only, 1 / total);
      if (only) return;
      first = false;
      start = i1 + 1;
      if (start > last) {
        finish(out, reinterpret_cast<const float*>(job.rest.data()), n, nullptr, total, job.threshold);
        return;
      }
    }
  }
  for (size_t i = start; i <= last; ++i) {
    const BlendingLayer& l = job.layers[i];
    if (l.weight <= 0) continue;
    const float* in = reinterpret_cast<const float*>(l.pose.data());
    const float* mask = l.joint_weights.empty() ? nullptr : l.joint_weights.data();
    if (i == last && !first && !masked && total >= job.threshold) {
      // The last layer folded into the normalisation; whatever it leaves, the usual way.
      const size_t done = accumulate_and_finish(out, in, n, l.weight, 1 / total);
      accumulate(out + 12 * done, in + 12 * done, n - done, l.weight, nullptr, nullptr, false);
      finish(out + 12 * done, reinterpret_cast<const float*>(job.rest.data()) + 12 * done, n - done, nullptr, total,
             job.threshold);
      return;
    }
    // With masks somewhere, every layer keeps the per-joint totals (a mask-less one as all 1s).
    accumulate(out, in, n, l.weight, mask, masked ? acc.data() : nullptr, first);
    if (masked && !mask)  // accumulate() adds per-joint weights only for masked layers
      for (size_t j = 0; j < n; ++j) acc[j] = first ? l.weight : acc[j] + l.weight;
    first = false;
  }
  finish(out, reinterpret_cast<const float*>(job.rest.data()), n, masked ? acc.data() : nullptr, total, job.threshold);
}

void run_slerp(const BlendingJob& job, std::vector<float>& acc) {
  const size_t n = job.rest.size();
  Transform* out = job.output.data();
  for (size_t j = 0; j < n; ++j) acc[j] = 0;
  for (const BlendingLayer& l : job.layers) {
    if (l.weight <= 0) continue;
    for (size_t j = 0; j < n; ++j) {
      const float w = joint_weight(l, j);
      if (!(w > 0)) continue;
      const Transform& in = l.pose[j];
      if (acc[j] == 0) {
        out[j] = in;
      } else {
        const float m = w / (acc[j] + w);
        out[j].translation += m * (in.translation - out[j].translation);
        out[j].scale += m * (in.scale - out[j].scale);
        out[j].rotation = slerp_short(out[j].rotation, in.rotation, m);
      }
      acc[j] += w;
    }
  }
  const float threshold = job.threshold;
  for (size_t j = 0; j < n; ++j) {
    const Transform& rest = job.rest[j];
    if (acc[j] == 0) {
      out[j] = rest;
    } else if (acc[j] < threshold) {
      const float m = (threshold - acc[j]) / threshold;
      out[j].translation += m * (rest.translation - out[j].translation);
      out[j].scale += m * (rest.scale - out[j].scale);
      out[j].rotation = slerp_short(out[j].rotation, rest.rotation, m);
    }
    out[j].rotation = normalized_or_identity(out[j].rotation);
  }
}

// 4×4 transpose (rows ↔ columns of four v4).
inline void transpose4(v4& a, v4& b, v4& c, v4& d) {
  const v4 t0 = __builtin_shufflevector(a, b, 0, 4, 1, 5), t1 = __builtin_shufflevector(a, b, 2, 6, 3, 7);
  const v4 t2 = __builtin_shufflevector(c, d, 0, 4, 1, 5), t3 = __builtin_shufflevector(c, d, 2, 6, 3, 7);
  a = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
  b = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
  c = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
  d = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
}

// An additive layer, nlerp flavour: t += w·Δt, s ⊙= 1 + w·(Δs − 1), q ← q·nlerp(1, Δq, w). Four
// joints at a time with their quaternions transposed (x, y, z, w lanes), so the products and
// normalisations run across joints; a joint of weight 0 comes out unchanged (normalised).
ANIMKIT_CLONES void add_layer_nlerp(float* __restrict out, const float* __restrict in, size_t n, float weight,
                                    const float* __restrict mask) {
  const v4 one = {1, 1, 1, 1}, zero = {0, 0, 0, 0};
  for (size_t j = 0; j < n; j += 4) {
    const size_t m = std::min<size_t>(4, n - j);
    float* o = out + 12 * j;
    const float* d = in + 12 * j;
    v4 w = zero;
    for (size_t k = 0; k < m; ++k) w[k] = mask ? weight * mask[j + k] : weight;
    w = w > 0 ? w : zero;
    // Quaternions of the block (missing joints of a short block: identities).
    v4 q[4], p[4];
    for (size_t k = 0; k < 4; ++k) {
      q[k] = k < m ? load4(o + 12 * k + 4) : v4{0, 0, 0, 1};
      p[k] = k < m ? load4(d + 12 * k + 4) : v4{0, 0, 0, 1};
    }
    transpose4(q[0], q[1], q[2], q[3]);  // now q[0] = x lanes, ..., q[3] = w lanes
    transpose4(p[0], p[1], p[2], p[3]);
    // nlerp(1, Δq, w) on the identity's hemisphere.
    const v4 sign = p[3] < 0 ? -one : one;
    for (int c = 0; c < 4; ++c) p[c] = w * sign * p[c];
    p[3] += one - w;
    const v4 pn = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + p[3] * p[3];
    const v4 pi = inverse_sqrt4(pn);
    for (int c = 0; c < 4; ++c) p[c] *= pi;
    // r = q ⊗ p.
    v4 r[4];
    r[0] = q[3] * p[0] + q[0] * p[3] + q[1] * p[2] - q[2] * p[1];
    r[1] = q[3] * p[1] - q[0] * p[2] + q[1] * p[3] + q[2] * p[0];
    r[2] = q[3] * p[2] + q[0] * p[1] - q[1] * p[0] + q[2] * p[3];
    r[3] = q[3] * p[3] - q[0] * p[0] - q[1] * p[1] - q[2] * p[2];
    const v4 rn = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
    const v4 ri = inverse_sqrt4(rn);
    const i4 ok = (rn > 1e-30f) & (rn < 1e30f) & (pn > 1e-30f);
    for (int c = 0; c < 4; ++c) r[c] = ok ? r[c] * ri : (c == 3 ? one : zero);
    transpose4(r[0], r[1], r[2], r[3]);
    for (size_t k = 0; k < m; ++k) {
      store4(o + 12 * k, load4(o + 12 * k) + w[k] * load4(d + 12 * k));
      store4(o + 12 * k + 4, r[k]);
      store4(o + 12 * k + 8, load4(o + 12 * k + 8) * (one + w[k] * (load4(d + 12 * k + 8) - one)));
    }
  }
}

void run_additive(const BlendingJob& job) {
  const size_t n = job.rest.size();
  Transform* out = job.output.data();
  for (const BlendingLayer& l : job.additive_layers) {
    if (l.weight <= 0) continue;
    if (job.rotation == RotationBlend::Nlerp) {
      add_layer_nlerp(reinterpret_cast<float*>(out), reinterpret_cast<const float*>(l.pose.data()), n, l.weight,
                      l.joint_weights.empty() ? nullptr : l.joint_weights.data());
      continue;
    }
    for (size_t j = 0; j < n; ++j) {
      const float w = joint_weight(l, j);
      if (!(w > 0)) continue;
      const Transform& d = l.pose[j];
      out[j].translation += w * d.translation;
      out[j].scale = out[j].scale.cwiseProduct(Vec3::Ones() + w * (d.scale - Vec3::Ones()));
      out[j].rotation = normalized_or_identity(out[j].rotation * slerp_short(Quat::Identity(), d.rotation, w));
    }
  }
}
}  // namespace

bool BlendingJob::validate() const {
  const size_t n = rest.size();
  if (!context || output.size() != n || !(threshold > 0) || !std::isfinite(threshold)) return false;
  for (const BlendingLayer& l : layers)
    if (!valid_layer(l, n)) return false;
  for (const BlendingLayer& l : additive_layers)
    if (!valid_layer(l, n)) return false;
  return true;
}

bool BlendingJob::run() const {
  if (!validate()) return false;
  std::vector<float>& acc = context->accumulated;
  if (acc.size() < rest.size()) acc.resize(rest.size());
  if (rotation == RotationBlend::Slerp)
    run_slerp(*this, acc);
  else
    run_nlerp(*this, acc);
  run_additive(*this);
  return true;
}

}  // namespace animkit::blend
