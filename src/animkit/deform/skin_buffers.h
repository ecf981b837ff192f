#pragma once
// What every skinning job (linear blend, rigid, dual quaternion) checks about its mesh spans,
// and the AVX-512 building blocks their kernels share: one definition, so the jobs cannot
// drift apart. Internal to the deform module.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace animkit::detail {

inline bool spans_overlap(std::span<const float> a, std::span<const float> b) {
  if (a.empty() || b.empty()) return false;
  return a.data() < b.data() + b.size() && b.data() < a.data() + a.size();
}

/// Sizes agree (positions a multiple of 3, joints and weights vertex_count × influences,
/// normals as many as positions or none) and no output overlaps an input or the other output.
template <class Job>
bool skin_buffers_ok(const Job& job, std::string* why) {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (job.influences <= 0) return fail("influences must be positive");
  if (job.in_positions.size() % 3) return fail("positions are not a multiple of 3 floats");
  const size_t n = job.in_positions.size() / 3;
  if (job.out_positions.size() != job.in_positions.size()) return fail("output positions size differs from input");
  if (job.joints.size() != n * job.influences || job.weights.size() != n * job.influences)
    return fail("joints/weights size is not vertex_count × influences");
  if (!job.out_normals.empty() && job.in_normals.size() != job.in_positions.size())
    return fail("normals size differs from positions");
  if (!job.out_normals.empty() && job.out_normals.size() != job.in_normals.size())
    return fail("output normals size differs from input");
  if (spans_overlap(job.in_positions, job.out_positions) || spans_overlap(job.in_normals, job.out_normals) ||
      spans_overlap(job.in_positions, job.out_normals) || spans_overlap(job.in_normals, job.out_positions) ||
      spans_overlap(job.out_positions, job.out_normals))
    return fail("input and output buffers overlap");
  return true;
}

/// Largest joint index in the span (0 if empty); vectorised (skinning.cpp).
uint16_t max_joint_index(std::span<const uint16_t> joints);

}  // namespace animkit::detail

namespace animkit {
struct SkinningJob;
struct DualQuatSkinningJob;
}  // namespace animkit

namespace animkit::detail {

/// The portable (target_clones) kernels of SkinningJob::Run and DualQuatSkinningJob::Run, run
/// whatever the CPU supports: what Run falls back to without AVX-512, and the reference the
/// tests compare the AVX-512 kernels with. Same contract as Run (sizes checked, joint indices
/// not).
bool run_skinning_scalar(const SkinningJob& job, size_t begin = 0, size_t end = SIZE_MAX);
bool run_dual_quat_skinning_scalar(const DualQuatSkinningJob& job, size_t begin = 0, size_t end = SIZE_MAX);

}  // namespace animkit::detail

// ---------------------------------------------------------------------------------------------
// AVX-512 building blocks shared by the LBS/rigid kernel (skinning.cpp) and the DQS kernel
// (dual_quaternion_skinning.cpp). Functions carry __attribute__((target)), so the rest of the
// library stays baseline x86-64; callers check have_avx512() at run time before using them.
#include "animkit/core/multiversion.h"
#ifdef ANIMKIT_HAVE_AVX512_KERNELS
#define ANIMKIT_SKIN_AVX512 1
#include <immintrin.h>

#include <cstring>

#define ANIMKIT_AVX512 ANIMKIT_TARGET_AVX512

// GCC 12's AVX-512 headers initialise _mm512_undefined_*() from themselves, which trips
// -Wuninitialized inside _mm512_srli_epi32 / _mm512_shuffle_f32x4 (GCC PR 105593, fixed in 13).
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace animkit::detail::avx512 {

/// AVX-512 F/BW/DQ/VL + FMA, with the OS saving zmm state (core/multiversion.h).
inline bool have_avx512() { return cpu_has_avx512(); }

constexpr size_t kStreamMinVertices = size_t(1) << 16;  // ≥ 1.5 MiB of output: stream it

struct alignas(64) PermuteIndices {
  int32_t pos_in1[3][16], pos_in2[3][16];    // AoS xyz ×16 → x, y, z
  int32_t pos_out1[3][16], pos_out2[3][16];  // x, y, z → AoS ×16
  int32_t w_lo[16], w_hi[16];                // weights 4×16 → (w0|w1), (w2|w3) half-vectors
  int32_t j_even[16], j_odd[16];             // joint pairs (j0,j1), (j2,j3) per vertex
};

constexpr PermuteIndices make_indices() {
  PermuteIndices p{};
  for (int c = 0; c < 3; ++c)
    for (int l = 0; l < 16; ++l) {
      const int src = 3 * l + c;  // float index of component c of vertex l in the 48-float block
      p.pos_in1[c][l] = src < 32 ? src : 0;
      p.pos_in2[c][l] = src < 32 ? l : 16 + (src - 32);
    }
  for (int part = 0; part < 3; ++part)
    for (int i = 0; i < 16; ++i) {
      const int f = 16 * part + i, v = f / 3, c = f % 3;
      // step 1 mixes x (0..15) and y (16..31); step 2 mixes that (0..15) and z (16..31)
      p.pos_out1[part][i] = c == 0 ? v : c == 1 ? 16 + v : 0;
      p.pos_out2[part][i] = c == 2 ? 16 + v : i;
    }
  for (int l = 0; l < 8; ++l) {
    p.w_lo[l] = 4 * l + 0;
    p.w_lo[8 + l] = 4 * l + 1;
    p.w_hi[l] = 4 * l + 2;
    p.w_hi[8 + l] = 4 * l + 3;
  }
  for (int l = 0; l < 16; ++l) {
    p.j_even[l] = 2 * l;
    p.j_odd[l] = 2 * l + 1;
  }
  return p;
}

inline constexpr PermuteIndices kIdx = make_indices();

ANIMKIT_AVX512 inline __m512i ld_idx(const int32_t* p) { return _mm512_load_si512(p); }
ANIMKIT_AVX512 inline __mmask16 mask16(long n) {
  return n >= 16 ? __mmask16(0xFFFF) : n <= 0 ? __mmask16(0) : __mmask16((1u << n) - 1);
}
ANIMKIT_AVX512 inline __mmask32 mask32(long n) {
  return n >= 32 ? __mmask32(0xFFFFFFFFu) : n <= 0 ? __mmask32(0) : __mmask32((1u << n) - 1);
}

/// AoS xyz of 16 vertices (48 floats at p; only the first `count` vertices are read) → SoA.
template <bool Partial>
ANIMKIT_AVX512 inline void load_xyz(const float* p, long count, __m512& x, __m512& y, __m512& z) {
  __m512 a, b, c;
  if (Partial) {
    a = _mm512_maskz_loadu_ps(mask16(3 * count), p);
    b = _mm512_maskz_loadu_ps(mask16(3 * count - 16), p + 16);
    c = _mm512_maskz_loadu_ps(mask16(3 * count - 32), p + 32);
  } else {
    a = _mm512_loadu_ps(p);
    b = _mm512_loadu_ps(p + 16);
    c = _mm512_loadu_ps(p + 32);
  }
  x = _mm512_permutex2var_ps(_mm512_permutex2var_ps(a, ld_idx(kIdx.pos_in1[0]), b), ld_idx(kIdx.pos_in2[0]), c);
  y = _mm512_permutex2var_ps(_mm512_permutex2var_ps(a, ld_idx(kIdx.pos_in1[1]), b), ld_idx(kIdx.pos_in2[1]), c);
  z = _mm512_permutex2var_ps(_mm512_permutex2var_ps(a, ld_idx(kIdx.pos_in1[2]), b), ld_idx(kIdx.pos_in2[2]), c);
}

/// SoA x, y, z of 16 vertices → AoS at p (the first `count` vertices only when Partial;
/// streaming stores when Stream, which needs p 64-byte aligned).
template <bool Partial, bool Stream>
ANIMKIT_AVX512 inline void store_xyz(float* p, long count, __m512 x, __m512 y, __m512 z) {
  const __m512 a =
      _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, ld_idx(kIdx.pos_out1[0]), y), ld_idx(kIdx.pos_out2[0]), z);
  const __m512 b =
      _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, ld_idx(kIdx.pos_out1[1]), y), ld_idx(kIdx.pos_out2[1]), z);
  const __m512 c =
      _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, ld_idx(kIdx.pos_out1[2]), y), ld_idx(kIdx.pos_out2[2]), z);
  if (Partial) {
    _mm512_mask_storeu_ps(p, mask16(3 * count), a);
    _mm512_mask_storeu_ps(p + 16, mask16(3 * count - 16), b);
    _mm512_mask_storeu_ps(p + 32, mask16(3 * count - 32), c);
  } else if (Stream) {
    _mm512_stream_ps(p, a);
    _mm512_stream_ps(p + 16, b);
    _mm512_stream_ps(p + 32, c);
  } else {
    _mm512_storeu_ps(p, a);
    _mm512_storeu_ps(p + 16, b);
    _mm512_storeu_ps(p + 32, c);
  }
}

/// Joints (4 × u16) and weights (4 × float) of 16 vertices → one vector per slot k: idx[k]
/// (joint index per lane) and w[k].
ANIMKIT_AVX512 inline void soa_joints_weights(const uint16_t* J, const float* W, __m512i* idx, __m512* w) {
  const __m512i ja = _mm512_loadu_si512(J), jb = _mm512_loadu_si512(J + 32);
  // As u32 lanes, vertex l holds (j0 | j1 << 16) in dword 2l and (j2 | j3 << 16) in 2l + 1.
  const __m512i j01 = _mm512_permutex2var_epi32(ja, ld_idx(kIdx.j_even), jb);
  const __m512i j23 = _mm512_permutex2var_epi32(ja, ld_idx(kIdx.j_odd), jb);
  const __m512i lo16 = _mm512_set1_epi32(0xFFFF);
  idx[0] = _mm512_and_si512(j01, lo16);
  idx[1] = _mm512_srli_epi32(j01, 16);
  idx[2] = _mm512_and_si512(j23, lo16);
  idx[3] = _mm512_srli_epi32(j23, 16);
  const __m512 wa = _mm512_loadu_ps(W), wb = _mm512_loadu_ps(W + 16), wc = _mm512_loadu_ps(W + 32),
               wd = _mm512_loadu_ps(W + 48);
  // wa..wd hold vertices 0–3, 4–7, 8–11, 12–15 (4 floats each) → w[k] per lane.
  const __m512 t01a = _mm512_permutex2var_ps(wa, ld_idx(kIdx.w_lo), wb);  // w0 v0–7 | w1 v0–7
  const __m512 t01b = _mm512_permutex2var_ps(wc, ld_idx(kIdx.w_lo), wd);  // w0 v8–15 | w1 v8–15
  const __m512 t23a = _mm512_permutex2var_ps(wa, ld_idx(kIdx.w_hi), wb);
  const __m512 t23b = _mm512_permutex2var_ps(wc, ld_idx(kIdx.w_hi), wd);
  w[0] = _mm512_shuffle_f32x4(t01a, t01b, _MM_SHUFFLE(1, 0, 1, 0));
  w[1] = _mm512_shuffle_f32x4(t01a, t01b, _MM_SHUFFLE(3, 2, 3, 2));
  w[2] = _mm512_shuffle_f32x4(t23a, t23b, _MM_SHUFFLE(1, 0, 1, 0));
  w[3] = _mm512_shuffle_f32x4(t23a, t23b, _MM_SHUFFLE(3, 2, 3, 2));
}

/// The heaviest slot's joint per lane (strictly heavier than every earlier slot: ties go to
/// the first, as in the scalar kernels).
ANIMKIT_AVX512 inline __m512i heaviest_joint(const __m512i* idx, const __m512* w) {
  __m512 wbest = w[0];
  __m512i best = idx[0];
  for (int k = 1; k < 4; ++k) {
    const __mmask16 gt = _mm512_cmp_ps_mask(w[k], wbest, _CMP_GT_OQ);
    wbest = _mm512_mask_blend_ps(gt, wbest, w[k]);
    best = _mm512_mask_blend_epi32(gt, best, idx[k]);
  }
  return best;
}

/// A partial step's joints and weights copied into zero-padded 16-vertex buffers (joint 0,
/// weight 0 past `count`), so the step can read whole vectors.
ANIMKIT_AVX512 inline void pad_influences(const uint16_t* J, const float* W, long count, uint16_t* jbuf, float* wbuf) {
  _mm512_store_si512(jbuf, _mm512_maskz_loadu_epi16(mask32(4 * count), J));
  _mm512_store_si512(jbuf + 32, _mm512_maskz_loadu_epi16(mask32(4 * count - 32), J + 32));
  for (int i = 0; i < 4; ++i)
    _mm512_store_ps(wbuf + 16 * i, _mm512_maskz_loadu_ps(mask16(4 * count - 16 * i), W + 16 * i));
}

/// Software prefetch of the inputs of vertex v on (16 vertices: 3 lines of positions, 3 of
/// normals, 2 of joints, 4 of weights; prefetches never fault, so reading past the end is
/// harmless). always_inline is needed: GCC 12's IPA pure-const pass marks an out-of-line
/// function whose only effect is __builtin_prefetch as const and deletes its calls (the kernel
/// before this one lost its prefetches that way: objdump showed no prefetcht0).
constexpr size_t kPrefetchVertices = 16 * 16;  // 256 vertices (~12 KiB of input) ahead

ANIMKIT_AVX512 __attribute__((always_inline)) inline void prefetch_inputs(const uint16_t* J, const float* W,
                                                                          const float* P, const float* N, size_t v) {
  const char* p = reinterpret_cast<const char*>(P + 3 * v);
  const char* j = reinterpret_cast<const char*>(J + 4 * v);
  const char* w = reinterpret_cast<const char*>(W + 4 * v);
  for (int i = 0; i < 192; i += 64) _mm_prefetch(p + i, _MM_HINT_T0);
  if (N) {
    const char* n = reinterpret_cast<const char*>(N + 3 * v);
    for (int i = 0; i < 192; i += 64) _mm_prefetch(n + i, _MM_HINT_T0);
  }
  for (int i = 0; i < 128; i += 64) _mm_prefetch(j + i, _MM_HINT_T0);
  for (int i = 0; i < 256; i += 64) _mm_prefetch(w + i, _MM_HINT_T0);
}

/// Runs a 16-vertex step kernel over [begin, end): `k.template step<Partial, Stream>(v, count)`
/// skins vertices v … v + count − 1 (count = 16 unless Partial). Ranges of at least
/// kStreamMinVertices first align the position output to 64 bytes with a partial step
/// (16 vertices are 192 B, so it stays aligned) and then use streaming stores if the normal
/// output is aligned too; the inputs are prefetched kPrefetchVertices ahead.
template <class K>
ANIMKIT_AVX512 inline void run_steps(const K& k, const uint16_t* J, const float* W, const float* P, const float* N,
                                     const float* PO, const float* NO, size_t begin, size_t end) {
  size_t v = begin;
  const bool stream = end - begin >= kStreamMinVertices;
  if (stream) {
    const size_t mis = (reinterpret_cast<uintptr_t>(PO + 3 * v) & 63) / 4;  // in floats
    long lead = 0;
    while ((mis + 3 * lead) % 16 != 0 && lead < 16) ++lead;
    if (lead == 16) lead = 0;  // not float-aligned: cannot happen for float*, but stay safe
    if (lead) {
      k.template step<true, false>(v, lead);
      v += static_cast<size_t>(lead);
    }
  }
  const bool po_aligned = (reinterpret_cast<uintptr_t>(PO + 3 * v) & 63) == 0;
  const bool no_aligned = !NO || (reinterpret_cast<uintptr_t>(NO + 3 * v) & 63) == 0;
  if (stream && po_aligned && no_aligned) {
    for (; v + 16 <= end; v += 16) {
      prefetch_inputs(J, W, P, N, v + kPrefetchVertices);
      k.template step<false, true>(v, 16);
    }
    _mm_sfence();  // streaming stores are weakly ordered: make them visible before returning
  } else {
    for (; v + 16 <= end; v += 16) {
      prefetch_inputs(J, W, P, N, v + kPrefetchVertices);
      k.template step<false, false>(v, 16);
    }
  }
  if (v < end) k.template step<true, false>(v, static_cast<long>(end - v));
}

}  // namespace animkit::detail::avx512

#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ANIMKIT_SKIN_AVX512
