#include "animkit/blend/soa_blending_job.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "animkit/core/multiversion.h"

namespace animkit::blend {

namespace {
// Sixteen joints' worth of one component: GCC's vector extension (one AVX-512 register in the
// x86-64-v4 clone, two AVX2 registers in v3, four SSE ones in the baseline).
typedef float v16 __attribute__((vector_size(64)));
inline v16 load16(const float* p) {
  v16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store16(float* p, v16 v) { std::memcpy(p, &v, sizeof v); }
// 1/√x for sixteen lanes by vector arithmetic alone (no lane-by-lane square roots): the
// integer estimate then three Newton steps, to float precision (relative error under 1e-7
// for normal x).
inline v16 inverse_sqrt16(v16 x) {
  typedef int i16 __attribute__((vector_size(64)));
  i16 i;
  std::memcpy(&i, &x, sizeof i);
  i = 0x5f3759df - (i >> 1);
  v16 y;
  std::memcpy(&y, &i, sizeof y);
  const v16 h = 0.5f * x;
  for (int k = 0; k < 3; ++k) y = y * (1.5f - h * y * y);
  return y;
}

// Per-joint weights of block b: weight × mask (zero past the joints), or weight.
inline v16 block_weights(float weight, const float* mask, size_t b, size_t n) {
  if (!mask) return v16{} + weight;
  if (b + 16 <= n) return weight * load16(mask + b);
  v16 w = {};
  for (size_t k = 0; b + k < n; ++k) w[k] = weight * mask[b + k];
  return w;
}

// out = w·in (first) or out += w·in with the rotation on out's hemisphere, over every padded
// lane (padding holds identities on both sides); per-joint weights from a mask, summed into acc.
ANIMKIT_CLONES void soa_accumulate(float* __restrict o, const float* __restrict in, size_t S, size_t n, size_t lanes, float weight,
                                   const float* __restrict mask, float* __restrict acc, bool first) {
  for (size_t b = 0; b < lanes; b += 16) {
    const v16 w = block_weights(weight, mask, b, n);
    v16 x[SoaPose::Count], y[SoaPose::Count];
    for (int c = 0; c < SoaPose::Count; ++c) y[c] = load16(in + c * S + b);
    if (first) {
      for (int c = 0; c < SoaPose::Count; ++c) store16(o + c * S + b, w * y[c]);
    } else {
      for (int c = 0; c < SoaPose::Count; ++c) x[c] = load16(o + c * S + b);
      const v16 d = x[3] * y[3] + x[4] * y[4] + x[5] * y[5] + x[6] * y[6];
      const v16 sw = d < 0 ? -w : w;
      for (int c = 0; c < 3; ++c) store16(o + c * S + b, x[c] + w * y[c]);
      for (int c = 3; c < 7; ++c) store16(o + c * S + b, x[c] + sw * y[c]);
      for (int c = 7; c < 10; ++c) store16(o + c * S + b, x[c] + w * y[c]);
    }
    if (acc) store16(acc + b, (first ? v16{} : load16(acc + b)) + w);
  }
}

// The rest pose fills what is under the threshold; then division by the total and unit
// rotations (a degenerate sum: the identity).
ANIMKIT_CLONES void soa_finish(float* __restrict o, const float* __restrict rest, size_t S, size_t lanes, const float* __restrict acc, float total,
                               float threshold) {
  for (size_t b = 0; b < lanes; b += 16) {
    const v16 a = acc ? load16(acc + b) : v16{} + total;
    const v16 thr = v16{} + threshold;
    const v16 rw = a < thr ? thr - a : v16{};
    v16 x[SoaPose::Count], r[SoaPose::Count];
    for (int c = 0; c < SoaPose::Count; ++c) x[c] = load16(o + c * S + b), r[c] = load16(rest + c * S + b);
    const v16 d = x[3] * r[3] + x[4] * r[4] + x[5] * r[5] + x[6] * r[6];
    const v16 sr = d < 0 ? -rw : rw;
    const v16 inv = 1 / (a > thr ? a : thr);
    for (int c = 0; c < 3; ++c) store16(o + c * S + b, (x[c] + rw * r[c]) * inv);
    for (int c = 7; c < 10; ++c) store16(o + c * S + b, (x[c] + rw * r[c]) * inv);
    for (int c = 3; c < 7; ++c) x[c] += sr * r[c];
    const v16 n2 = x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6];
    const auto ok = n2 > 1e-30f;  // also false for NaN: the identity
    const v16 k = inverse_sqrt16(ok ? n2 : v16{} + 1);
    for (int c = 3; c < 6; ++c) store16(o + c * S + b, ok ? x[c] * k : v16{});
    store16(o + 6 * S + b, ok ? x[6] * k : v16{} + 1);
  }
}

// An additive layer: t += w·Δt, s ⊙= 1 + w·(Δs − 1), q ← q·nlerp(1, Δq, w).
ANIMKIT_CLONES void soa_add(float* __restrict o, const float* __restrict d, size_t S, size_t n, size_t lanes, float weight, const float* __restrict mask) {
  for (size_t b = 0; b < lanes; b += 16) {
    v16 w = block_weights(weight, mask, b, n);
    w = w > 0 ? w : v16{};
    v16 x[SoaPose::Count], y[SoaPose::Count];
    for (int c = 0; c < SoaPose::Count; ++c) x[c] = load16(o + c * S + b), y[c] = load16(d + c * S + b);
    for (int c = 0; c < 3; ++c) store16(o + c * S + b, x[c] + w * y[c]);
    for (int c = 7; c < 10; ++c) store16(o + c * S + b, x[c] * (1 + w * (y[c] - 1)));
    const v16 sg = y[6] < 0 ? -w : w;
    v16 px = sg * y[3], py = sg * y[4], pz = sg * y[5], pw = sg * y[6] + (1 - w);
    const v16 pn = px * px + py * py + pz * pz + pw * pw;
    const v16 pk = inverse_sqrt16(pn > 1e-30f ? pn : v16{} + 1);
    px *= pk, py *= pk, pz *= pk, pw *= pk;
    const v16 rx = x[6] * px + x[3] * pw + x[4] * pz - x[5] * py;
    const v16 ry = x[6] * py - x[3] * pz + x[4] * pw + x[5] * px;
    const v16 rz = x[6] * pz + x[3] * py - x[4] * px + x[5] * pw;
    const v16 rw = x[6] * pw - x[3] * px - x[4] * py - x[5] * pz;
    const v16 rn = rx * rx + ry * ry + rz * rz + rw * rw;
    const auto ok = rn > 1e-30f;
    const v16 rk = inverse_sqrt16(ok ? rn : v16{} + 1);
    store16(o + 3 * S + b, ok ? rx * rk : v16{});
    store16(o + 4 * S + b, ok ? ry * rk : v16{});
    store16(o + 5 * S + b, ok ? rz * rk : v16{});
    store16(o + 6 * S + b, ok ? rw * rk : v16{} + 1);
  }
}

bool finite_nonnegative(float w) { return std::isfinite(w) && w >= 0; }
bool valid(const SoaBlendingLayer& l, size_t n) {
  if (!l.pose || l.pose->joints() != n || !finite_nonnegative(l.weight)) return false;
  if (!l.joint_weights.empty()) {
    if (l.joint_weights.size() != n) return false;
    for (float w : l.joint_weights)
      if (!finite_nonnegative(w)) return false;
  }
  return true;
}
}  // namespace

bool SoaBlendingJob::validate() const {
  if (!rest || !output || !context || output->joints() != rest->joints() || !(threshold > 0) ||
      !std::isfinite(threshold))
    return false;
  const size_t n = rest->joints();
  for (const SoaBlendingLayer& l : layers)
    if (!valid(l, n) || l.pose == output) return false;
  for (const SoaBlendingLayer& l : additive_layers)
    if (!valid(l, n) || l.pose == output) return false;
  return output != rest;
}

bool SoaBlendingJob::run() const {
  if (!validate()) return false;
  const size_t n = rest->joints();
  bool masked = false;
  for (const SoaBlendingLayer& l : layers) masked = masked || (l.weight > 0 && !l.joint_weights.empty());
  const size_t lanes = rest->stride();  // whole blocks of 16 (padding: identities)
  std::vector<float>& acc = context->accumulated;
  if (masked && acc.size() < lanes) acc.resize(lanes);
  float* o = (*output)[SoaPose::Tx];
  const size_t S = rest->stride();
  float total = 0;
  bool first = true;
  for (const SoaBlendingLayer& l : layers) {
    if (l.weight <= 0) continue;
    soa_accumulate(o, (*l.pose)[SoaPose::Tx], S, n, lanes, l.weight,
                   l.joint_weights.empty() ? nullptr : l.joint_weights.data(), masked ? acc.data() : nullptr, first);
    total += l.weight;
    first = false;
  }
  if (first) {  // no layer with weight: the rest pose
    for (int c = 0; c < SoaPose::Count; ++c) {
      const auto k = static_cast<SoaPose::Component>(c);
      std::copy((*rest)[k], (*rest)[k] + lanes, (*output)[k]);
    }
  } else {
    soa_finish(o, (*rest)[SoaPose::Tx], S, lanes, masked ? acc.data() : nullptr, total, threshold);
  }
  for (const SoaBlendingLayer& l : additive_layers)
    if (l.weight > 0)
      soa_add(o, (*l.pose)[SoaPose::Tx], S, n, lanes, l.weight, l.joint_weights.empty() ? nullptr : l.joint_weights.data());
  return true;
}

}  // namespace animkit::blend
