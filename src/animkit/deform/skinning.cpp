#include "animkit/deform/skinning.h"

#include "animkit/core/multiversion.h"

#include "animkit/deform/skin_buffers.h"

#include <algorithm>
#include <atomic>
#include <barrier>
#include <cassert>
#include <cstring>
#include <thread>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(ANIMKIT_NO_MULTIVERSION)
#define ANIMKIT_X86_DISPATCH 1
#include <immintrin.h>
#endif

namespace animkit {

SkinMatrix SkinMatrix::from(const Mat4& a) {
  SkinMatrix s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s.m[r * 4 + c] = a(r, c);
  return s;
}

Mat4 SkinMatrix::to_mat4() const {
  Mat4 a = Mat4::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) a(r, c) = m[r * 4 + c];
  return a;
}

void skinning_palette(std::span<const Mat4> joint_world, std::span<const Mat4> inverse_bind,
                      std::span<SkinMatrix> out) {
  assert(joint_world.size() == inverse_bind.size() && out.size() >= joint_world.size());
  for (size_t i = 0; i < joint_world.size(); ++i) out[i] = SkinMatrix::from(joint_world[i] * inverse_bind[i]);
}


// The kernels. target_clones builds each for AVX-512, AVX2+FMA and baseline x86-64 and picks
// one at load time from the CPU's features, so one binary runs everywhere and uses 512-bit
// vectors where they exist (never -march=native).

ANIMKIT_CLONES
static void lbs4(const SkinMatrix* __restrict pal, const uint16_t* __restrict J, const float* __restrict W,
                 const float* __restrict P, const float* __restrict N, float* __restrict PO, float* __restrict NO,
                 size_t begin, size_t end) {
  for (size_t v = begin; v < end; ++v) {
    const float* m0 = pal[J[4 * v + 0]].m;
    const float* m1 = pal[J[4 * v + 1]].m;
    const float* m2 = pal[J[4 * v + 2]].m;
    const float* m3 = pal[J[4 * v + 3]].m;
    const float w0 = W[4 * v + 0], w1 = W[4 * v + 1], w2 = W[4 * v + 2], w3 = W[4 * v + 3];
    float m[12];
    for (int i = 0; i < 12; ++i) m[i] = w0 * m0[i] + w1 * m1[i] + w2 * m2[i] + w3 * m3[i];
    const float x = P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
    PO[3 * v + 0] = m[0] * x + m[1] * y + m[2] * z + m[3];
    PO[3 * v + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    PO[3 * v + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
    if (N) {
      const float a = N[3 * v], b = N[3 * v + 1], c = N[3 * v + 2];
      NO[3 * v + 0] = m[0] * a + m[1] * b + m[2] * c;
      NO[3 * v + 1] = m[4] * a + m[5] * b + m[6] * c;
      NO[3 * v + 2] = m[8] * a + m[9] * b + m[10] * c;
    }
  }
}

ANIMKIT_CLONES
static void lbs_any(const SkinMatrix* __restrict pal, int K, const uint16_t* __restrict J, const float* __restrict W,
                    const float* __restrict P, const float* __restrict N, float* __restrict PO,
                    float* __restrict NO, size_t begin, size_t end) {
  for (size_t v = begin; v < end; ++v) {
    float m[12] = {0};
    for (int k = 0; k < K; ++k) {
      const float w = W[K * v + k];
      if (w == 0) continue;
      const float* mk = pal[J[K * v + k]].m;
      for (int i = 0; i < 12; ++i) m[i] += w * mk[i];
    }
    const float x = P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
    PO[3 * v + 0] = m[0] * x + m[1] * y + m[2] * z + m[3];
    PO[3 * v + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    PO[3 * v + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
    if (N) {
      const float a = N[3 * v], b = N[3 * v + 1], c = N[3 * v + 2];
      NO[3 * v + 0] = m[0] * a + m[1] * b + m[2] * c;
      NO[3 * v + 1] = m[4] * a + m[5] * b + m[6] * c;
      NO[3 * v + 2] = m[8] * a + m[9] * b + m[10] * c;
    }
  }
}

static void rigid(const SkinMatrix* pal, int K, const uint16_t* J, const float* W, const float* P, const float* N,
                  float* PO, float* NO, size_t begin, size_t end) {
  for (size_t v = begin; v < end; ++v) {
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (W[K * v + k] > W[K * v + best]) best = k;
    const float* m = pal[J[K * v + best]].m;
    const float x = P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
    PO[3 * v + 0] = m[0] * x + m[1] * y + m[2] * z + m[3];
    PO[3 * v + 1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    PO[3 * v + 2] = m[8] * x + m[9] * y + m[10] * z + m[11];
    if (N) {
      const float a = N[3 * v], b = N[3 * v + 1], c = N[3 * v + 2];
      NO[3 * v + 0] = m[0] * a + m[1] * b + m[2] * c;
      NO[3 * v + 1] = m[4] * a + m[5] * b + m[6] * c;
      NO[3 * v + 2] = m[8] * a + m[9] * b + m[10] * c;
    }
  }
}

// Largest joint index in [J, J + n) (0 for n = 0): a max-reduction the compiler vectorises,
// unlike an early-exit scan.
ANIMKIT_CLONES
static uint16_t max_joint(const uint16_t* __restrict J, size_t n) {
  uint16_t m = 0;
  for (size_t i = 0; i < n; ++i) m = std::max(m, J[i]);
  return m;
}

static bool sizes_ok(const SkinningJob& job, std::string* why) { return detail::skin_buffers_ok(job, why); }

uint16_t detail::max_joint_index(std::span<const uint16_t> joints) { return max_joint(joints.data(), joints.size()); }

static bool joints_ok(const SkinningJob& job, size_t first, size_t count) {
  if (count == 0) return true;
  return size_t(max_joint(job.joints.data() + first, count)) < job.palette.size();
}

bool SkinningJob::Validate(std::string* why, bool check_joint_indices) const {
  if (!sizes_ok(*this, why)) return false;
  if (check_joint_indices && !joints_ok(*this, 0, joints.size())) {
    if (why) *why = "a joint index is outside the palette";
    return false;
  }
  return true;
}

#ifdef ANIMKIT_X86_DISPATCH
// ---------------------------------------------------------------------------------------------
// AVX-512 kernel for 4 influences (linear and rigid) and palettes of up to 64 joints, chosen at
// run time (__builtin_cpu_supports) when the CPU has AVX-512 F/BW/DQ/VL.
//
// 16 vertices per step, one vertex per lane (SoA in registers): positions, normals, joints and
// weights are loaded as they lie in memory (AoS) and transposed in registers with two-source
// permutes; the palette is transposed once per Run into 12 tables of 64 floats (element e of
// every joint), so fetching element e of joint j for 16 lanes is a register table look-up
// (two vpermt2ps over 32 entries each and a blend on bit 5 of the index) instead of a gather.
// Partial steps (range ends, alignment prologue) run the same code with masked loads and
// stores, so every vertex gets bit-identical results whichever range it is part of (Run and
// run_parallel agree exactly). Outputs of large ranges are written with streaming stores, which
// skip the read-for-ownership of the output lines (the kernel is memory bound).
#define ANIMKIT_AVX512 __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,fma")))

// GCC 12's AVX-512 headers initialise _mm512_undefined_*() from themselves, which trips
// -Wuninitialized inside _mm512_srli_epi32 / _mm512_shuffle_f32x4 (GCC PR 105593, fixed in 13).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace {

constexpr size_t kStreamMinVertices = size_t(1) << 16;  // ≥ 1.5 MiB of output: stream it

struct alignas(64) PaletteTables {
  float t[12][64];
};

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

constexpr PermuteIndices kIdx = make_indices();

ANIMKIT_AVX512 inline __m512i ld_idx(const int32_t* p) { return _mm512_load_si512(p); }
ANIMKIT_AVX512 inline __mmask16 mask16(long n) {
  return n >= 16 ? __mmask16(0xFFFF) : n <= 0 ? __mmask16(0) : __mmask16((1u << n) - 1);
}
ANIMKIT_AVX512 inline __mmask32 mask32(long n) {
  return n >= 32 ? __mmask32(0xFFFFFFFFu) : n <= 0 ? __mmask32(0) : __mmask32((1u << n) - 1);
}

// AoS xyz of 16 vertices (48 floats at p; only the first `count` vertices are read) → SoA.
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

template <bool Partial, bool Stream>
ANIMKIT_AVX512 inline void store_xyz(float* p, long count, __m512 x, __m512 y, __m512 z) {
  const __m512 a = _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, ld_idx(kIdx.pos_out1[0]), y), ld_idx(kIdx.pos_out2[0]), z);
  const __m512 b = _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, ld_idx(kIdx.pos_out1[1]), y), ld_idx(kIdx.pos_out2[1]), z);
  const __m512 c = _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, ld_idx(kIdx.pos_out1[2]), y), ld_idx(kIdx.pos_out2[2]), z);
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

// Element e (its table: 64 floats) of joint idx[l] for every lane; hi = bit 5 of the index.
ANIMKIT_AVX512 inline __m512 lookup(const float* table, __m512i idx, __mmask16 hi) {
  const __m512 lo = _mm512_permutex2var_ps(_mm512_load_ps(table), idx, _mm512_load_ps(table + 16));
  const __m512 up = _mm512_permutex2var_ps(_mm512_load_ps(table + 32), idx, _mm512_load_ps(table + 48));
  return _mm512_mask_blend_ps(hi, lo, up);
}

// Row r of the blended 3×4 matrix applied to (a, b, c) plus d: d + m_r0 a + m_r1 b + m_r2 c.
ANIMKIT_AVX512 inline __m512 row(const __m512* m, int r, __m512 a, __m512 b, __m512 c, __m512 d) {
  return _mm512_fmadd_ps(m[4 * r + 2], c, _mm512_fmadd_ps(m[4 * r + 1], b, _mm512_fmadd_ps(m[4 * r], a, d)));
}

template <bool Rigid, bool Normals, bool Partial, bool Stream>
ANIMKIT_AVX512 inline void skin16(const PaletteTables& T, const uint16_t* J, const float* W, const float* P,
                                  const float* N, float* PO, float* NO, long count) {
  // Joints: 16 vertices × 4 u16 = two vectors; as u32 lanes, vertex l holds (j0 | j1 << 16) in
  // dword 2l and (j2 | j3 << 16) in dword 2l + 1. The table look-up reads bits 0–4 of each
  // lane and the blend bit 5, so the high half of a dword never needs clearing.
  __m512i ja, jb;
  __m512 wa, wb, wc, wd;
  if (Partial) {
    ja = _mm512_maskz_loadu_epi16(mask32(4 * count), J);
    jb = _mm512_maskz_loadu_epi16(mask32(4 * count - 32), J + 32);
    wa = _mm512_maskz_loadu_ps(mask16(4 * count), W);
    wb = _mm512_maskz_loadu_ps(mask16(4 * count - 16), W + 16);
    wc = _mm512_maskz_loadu_ps(mask16(4 * count - 32), W + 32);
    wd = _mm512_maskz_loadu_ps(mask16(4 * count - 48), W + 48);
  } else {
    ja = _mm512_loadu_si512(J);
    jb = _mm512_loadu_si512(J + 32);
    wa = _mm512_loadu_ps(W);
    wb = _mm512_loadu_ps(W + 16);
    wc = _mm512_loadu_ps(W + 32);
    wd = _mm512_loadu_ps(W + 48);
  }
  const __m512i j01 = _mm512_permutex2var_epi32(ja, ld_idx(kIdx.j_even), jb);
  const __m512i j23 = _mm512_permutex2var_epi32(ja, ld_idx(kIdx.j_odd), jb);
  __m512i idx[4] = {j01, _mm512_srli_epi32(j01, 16), j23, _mm512_srli_epi32(j23, 16)};
  // Weights: wa..wd hold vertices 0–3, 4–7, 8–11, 12–15 (4 floats each) → w[k] per lane.
  const __m512 t01a = _mm512_permutex2var_ps(wa, ld_idx(kIdx.w_lo), wb);  // w0 v0–7 | w1 v0–7
  const __m512 t01b = _mm512_permutex2var_ps(wc, ld_idx(kIdx.w_lo), wd);  // w0 v8–15 | w1 v8–15
  const __m512 t23a = _mm512_permutex2var_ps(wa, ld_idx(kIdx.w_hi), wb);
  const __m512 t23b = _mm512_permutex2var_ps(wc, ld_idx(kIdx.w_hi), wd);
  __m512 w[4] = {_mm512_shuffle_f32x4(t01a, t01b, _MM_SHUFFLE(1, 0, 1, 0)),
                 _mm512_shuffle_f32x4(t01a, t01b, _MM_SHUFFLE(3, 2, 3, 2)),
                 _mm512_shuffle_f32x4(t23a, t23b, _MM_SHUFFLE(1, 0, 1, 0)),
                 _mm512_shuffle_f32x4(t23a, t23b, _MM_SHUFFLE(3, 2, 3, 2))};
  const __m512i bit5 = _mm512_set1_epi32(32);
  __m512 m[12];
  if (Rigid) {
    // The heaviest slot (strictly heavier than every earlier one: ties go to the first).
    __m512 wbest = w[0];
    __m512i best = idx[0];
    for (int k = 1; k < 4; ++k) {
      const __mmask16 gt = _mm512_cmp_ps_mask(w[k], wbest, _CMP_GT_OQ);
      wbest = _mm512_mask_blend_ps(gt, wbest, w[k]);
      best = _mm512_mask_blend_epi32(gt, best, idx[k]);
    }
    const __mmask16 hi = _mm512_test_epi32_mask(best, bit5);
    for (int e = 0; e < 12; ++e) m[e] = lookup(T.t[e], best, hi);
  } else {
    const __mmask16 hi0 = _mm512_test_epi32_mask(idx[0], bit5);
    for (int e = 0; e < 12; ++e) m[e] = _mm512_mul_ps(w[0], lookup(T.t[e], idx[0], hi0));
    for (int k = 1; k < 4; ++k) {
      const __mmask16 hi = _mm512_test_epi32_mask(idx[k], bit5);
      for (int e = 0; e < 12; ++e) m[e] = _mm512_fmadd_ps(w[k], lookup(T.t[e], idx[k], hi), m[e]);
    }
  }
  __m512 x, y, z;
  load_xyz<Partial>(P, count, x, y, z);
  store_xyz<Partial, Stream>(PO, count, row(m, 0, x, y, z, m[3]), row(m, 1, x, y, z, m[7]),
                             row(m, 2, x, y, z, m[11]));
  if (Normals) {
    load_xyz<Partial>(N, count, x, y, z);
    const __m512 zero = _mm512_setzero_ps();
    store_xyz<Partial, Stream>(NO, count, row(m, 0, x, y, z, zero), row(m, 1, x, y, z, zero),
                               row(m, 2, x, y, z, zero));
  }
}

// Software prefetch of the inputs of the step `ahead` vertices on: 16 vertices are 3 lines of
// positions, 3 of normals, 2 of joints and 4 of weights. (Prefetches never fault, so reading
// past the end is harmless.)
constexpr size_t kPrefetchVertices = 16 * 16;  // 256 vertices (~12 KiB of input) ahead

template <bool Normals>
ANIMKIT_AVX512 inline void prefetch_inputs(const uint16_t* J, const float* W, const float* P, const float* N,
                                           size_t v) {
  const char* p = reinterpret_cast<const char*>(P + 3 * v);
  const char* j = reinterpret_cast<const char*>(J + 4 * v);
  const char* w = reinterpret_cast<const char*>(W + 4 * v);
  for (int i = 0; i < 192; i += 64) _mm_prefetch(p + i, _MM_HINT_T0);
  if (Normals) {
    const char* n = reinterpret_cast<const char*>(N + 3 * v);
    for (int i = 0; i < 192; i += 64) _mm_prefetch(n + i, _MM_HINT_T0);
  }
  for (int i = 0; i < 128; i += 64) _mm_prefetch(j + i, _MM_HINT_T0);
  for (int i = 0; i < 256; i += 64) _mm_prefetch(w + i, _MM_HINT_T0);
}

template <bool Rigid, bool Normals>
ANIMKIT_AVX512 void skin4_avx512(const SkinMatrix* pal, size_t np, const uint16_t* J, const float* W,
                                 const float* P, const float* N, float* PO, float* NO, size_t begin, size_t end) {
  PaletteTables T;
  std::memset(&T, 0, sizeof T);
  for (size_t j = 0; j < np; ++j)
    for (int e = 0; e < 12; ++e) T.t[e][j] = pal[j].m[e];
#define ANIMKIT_STEP(v, count, partial, stream)                                                          \
  skin16<Rigid, Normals, partial, stream>(T, J + 4 * (v), W + 4 * (v), P + 3 * (v), N ? N + 3 * (v) : nullptr, \
                                          PO + 3 * (v), NO ? NO + 3 * (v) : nullptr, count)
  size_t v = begin;
  const bool stream = end - begin >= kStreamMinVertices;
  if (stream) {
    // Align the position output to 64 bytes (16 vertices are 192 B, so it stays aligned).
    const size_t mis = (reinterpret_cast<uintptr_t>(PO + 3 * v) & 63) / 4;  // in floats, a multiple of 1
    long lead = 0;
    while ((mis + 3 * lead) % 16 != 0 && lead < 16) ++lead;
    if (lead == 16) lead = 0;  // not float-aligned: cannot happen for float*, but stay safe
    if (lead) {
      ANIMKIT_STEP(v, lead, true, false);
      v += lead;
    }
  }
  const bool po_aligned = (reinterpret_cast<uintptr_t>(PO + 3 * v) & 63) == 0;
  const bool no_aligned = !NO || (reinterpret_cast<uintptr_t>(NO + 3 * v) & 63) == 0;
  if (stream && po_aligned && no_aligned) {
    for (; v + 16 <= end; v += 16) {
      prefetch_inputs<Normals>(J, W, P, N, v + kPrefetchVertices);
      ANIMKIT_STEP(v, 16, false, true);
    }
    _mm_sfence();  // streaming stores are weakly ordered: make them visible before returning
  } else {
    for (; v + 16 <= end; v += 16) ANIMKIT_STEP(v, 16, false, false);
  }
  if (v < end) ANIMKIT_STEP(v, static_cast<long>(end - v), true, false);
#undef ANIMKIT_STEP
}

bool have_avx512() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma");
  }();
  return yes;
}

}  // namespace

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ANIMKIT_X86_DISPATCH

bool SkinningJob::Run(size_t begin, size_t end) const {
  if (!sizes_ok(*this, nullptr)) return false;
  end = std::min(end, vertex_count());
  if (begin >= end) return true;
  const float* N = out_normals.empty() ? nullptr : in_normals.data();
  float* NO = out_normals.empty() ? nullptr : out_normals.data();
#ifdef ANIMKIT_X86_DISPATCH
  // The choice depends only on the job and the CPU, never on the range, so any split of a mesh
  // into ranges gives bit-identical results.
  if (influences == 4 && palette.size() <= 64 && have_avx512()) {
    const bool rigid_method = method == SkinningMethod::Rigid;
    auto* kernel = rigid_method ? (N ? &skin4_avx512<true, true> : &skin4_avx512<true, false>)
                                : (N ? &skin4_avx512<false, true> : &skin4_avx512<false, false>);
    kernel(palette.data(), palette.size(), joints.data(), weights.data(), in_positions.data(), N,
           out_positions.data(), NO, begin, end);
    return true;
  }
#endif
  if (method == SkinningMethod::Rigid)
    rigid(palette.data(), influences, joints.data(), weights.data(), in_positions.data(), N, out_positions.data(), NO,
          begin, end);
  else if (influences == 4)
    lbs4(palette.data(), joints.data(), weights.data(), in_positions.data(), N, out_positions.data(), NO, begin, end);
  else
    lbs_any(palette.data(), influences, joints.data(), weights.data(), in_positions.data(), N, out_positions.data(), NO,
            begin, end);
  return true;
}

bool run_parallel(const SkinningJob& job, int threads) {
  if (!sizes_ok(job, nullptr)) return false;
  const size_t n = job.vertex_count();
  threads = std::max(1, threads);
  if (threads == 1 || n < 4096) return job.Validate() && job.Run();
  // Each thread checks the joint indices of its own range, all wait at a barrier, and only if
  // every range passed do they skin: the job is fully validated before any output is written,
  // with the O(n) index scan split over the threads too.
  const size_t chunk = (n + threads - 1) / threads;
  const size_t K = static_cast<size_t>(job.influences);
  std::atomic<bool> bad{false};
  std::barrier sync(threads);
  auto work = [&](int i) {
    const size_t b = std::min(n, i * chunk), e = std::min(n, (i + 1) * chunk);
    if (!joints_ok(job, b * K, (e - b) * K)) bad.store(true, std::memory_order_relaxed);
    sync.arrive_and_wait();
    if (!bad.load(std::memory_order_relaxed)) job.Run(b, e);
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work, i);
  work(0);
  for (auto& t : pool) t.join();
  return !bad.load();
}

}  // namespace animkit
