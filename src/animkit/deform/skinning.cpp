#include "animkit/deform/skinning.h"

#include "animkit/core/multiversion.h"
#include "animkit/core/parallel.h"

#include "animkit/deform/skin_buffers.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cstring>
#include <thread>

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
                    const float* __restrict P, const float* __restrict N, float* __restrict PO, float* __restrict NO,
                    size_t begin, size_t end) {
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

bool SkinningJob::validate(std::string* why, bool check_joint_indices) const {
  if (!sizes_ok(*this, why)) return false;
  if (check_joint_indices && !joints_ok(*this, 0, joints.size())) {
    if (why) *why = "a joint index is outside the palette";
    return false;
  }
  return true;
}

#ifdef ANIMKIT_SKIN_AVX512
// ---------------------------------------------------------------------------------------------
// AVX-512 kernel for 4 influences (linear and rigid), any palette size, chosen at run time
// (__builtin_cpu_supports) when the CPU has AVX-512 F/BW/DQ/VL.
//
// 16 vertices per step. The blend runs per vertex, AoS: each palette matrix is one zmm (its 12
// floats, row-major, padded to 16), so vertex v's blended matrix is Σ_k w_k M_{j_k}: 4 loads of
// 64-byte aligned matrices, 4 broadcast weights, 1 multiply and 3 FMAs. A 16×12 in-register
// transpose (unpack ps/pd within 128-bit lanes, then two shuffle_f32x4 levels: 60 shuffles)
// turns the 16 blended matrices into one vector per matrix element, and positions and normals
// are transformed SoA (their AoS ↔ SoA transposes are two-source permutes). Rigid skinning
// picks the heaviest slot's joint per lane first and loads that one matrix per vertex.
//
// This replaced a kernel that fetched every element of every influence from 64-entry register
// tables (48 look-ups of two vpermt2ps and a blend per step, and ~190 zmm loads of the tables,
// which did not fit in registers): that one saturated the load and shuffle ports, so it could
// not overlap with the memory stream, and it was limited to 64 joints.
//
// Palettes of up to kTableJoints entries are copied once per run() into a stack table of padded,
// 64-byte aligned matrices; larger ones are read in place with masked 48-byte loads.
// Partial steps (range ends, alignment prologue) run the same code on a zero-padded copy of
// their joints and weights with masked loads and stores, and no lane's arithmetic depends on
// another's, so every vertex gets bit-identical results whichever range it is part of (run() and
// run_parallel agree exactly).
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace {

using namespace detail::avx512;

constexpr size_t kTableJoints = 256;  // stack table: 16 KiB

struct alignas(64) PadMatrix {
  float m[16];
};

// r[v] (element e of vertex v in lane e) → m[e] (vertex v in lane v), e < 12.
ANIMKIT_AVX512 inline void transpose16x12(const __m512* r, __m512* m) {
  __m512 a[16];
  for (int i = 0; i < 8; ++i) {
    a[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);      // per 128-bit lane: r0[0] r1[0] r0[1] r1[1]
    a[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);  //                  r0[2] r1[2] r0[3] r1[3]
  }
  __m512 t[4][4];  // t[q][e]: 128-bit lane L holds element 4L + e of rows 4q … 4q + 3
  for (int q = 0; q < 4; ++q) {
    const __m512d l0 = _mm512_castps_pd(a[4 * q]), l1 = _mm512_castps_pd(a[4 * q + 2]);
    const __m512d h0 = _mm512_castps_pd(a[4 * q + 1]), h1 = _mm512_castps_pd(a[4 * q + 3]);
    t[q][0] = _mm512_castpd_ps(_mm512_unpacklo_pd(l0, l1));
    t[q][1] = _mm512_castpd_ps(_mm512_unpackhi_pd(l0, l1));
    t[q][2] = _mm512_castpd_ps(_mm512_unpacklo_pd(h0, h1));
    t[q][3] = _mm512_castpd_ps(_mm512_unpackhi_pd(h0, h1));
  }
  for (int e = 0; e < 4; ++e) {  // 128-bit lanes L = 0, 1, 2 of t[0..3][e] (lane 3 is padding)
    const __m512 u0 = _mm512_shuffle_f32x4(t[0][e], t[1][e], _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 u1 = _mm512_shuffle_f32x4(t[2][e], t[3][e], _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 u2 = _mm512_shuffle_f32x4(t[0][e], t[1][e], _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 u3 = _mm512_shuffle_f32x4(t[2][e], t[3][e], _MM_SHUFFLE(3, 2, 3, 2));
    m[e] = _mm512_shuffle_f32x4(u0, u1, _MM_SHUFFLE(2, 0, 2, 0));
    m[4 + e] = _mm512_shuffle_f32x4(u0, u1, _MM_SHUFFLE(3, 1, 3, 1));
    m[8 + e] = _mm512_shuffle_f32x4(u2, u3, _MM_SHUFFLE(2, 0, 2, 0));
  }
}

// Row r of the blended 3×4 matrix applied to (a, b, c) plus d: d + m_r0 a + m_r1 b + m_r2 c.
ANIMKIT_AVX512 inline __m512 row(const __m512* m, int r, __m512 a, __m512 b, __m512 c, __m512 d) {
  return _mm512_fmadd_ps(m[4 * r + 2], c, _mm512_fmadd_ps(m[4 * r + 1], b, _mm512_fmadd_ps(m[4 * r], a, d)));
}

template <bool Rigid, bool Normals, bool Padded>
struct Skin4 {
  const void* table;  // PadMatrix[] (Padded) or the caller's SkinMatrix[]
  const uint16_t* J;
  const float *W, *P, *N;
  float *PO, *NO;

  // Palette matrix j as one zmm (lanes 12–15 zero).
  ANIMKIT_AVX512 __m512 matrix(size_t j) const {
    if (Padded) return _mm512_load_ps(static_cast<const PadMatrix*>(table)[j].m);
    return _mm512_maskz_loadu_ps(0x0FFF, static_cast<const SkinMatrix*>(table)[j].m);
  }

  template <bool Partial, bool Stream>
  ANIMKIT_AVX512 void step(size_t v, long count) const {
    const uint16_t* j = J + 4 * v;
    const float* w = W + 4 * v;
    alignas(64) uint16_t jbuf[64];
    alignas(64) float wbuf[64];
    if (Partial) {
      pad_influences(j, w, count, jbuf, wbuf);
      j = jbuf;
      w = wbuf;
    }
    __m512 r[16];
    if (Rigid) {
      __m512i idx[4];
      __m512 wk[4];
      soa_joints_weights(j, w, idx, wk);
      alignas(64) int32_t best[16];
      _mm512_store_si512(best, heaviest_joint(idx, wk));
#pragma GCC unroll 16
      for (int i = 0; i < 16; ++i) r[i] = matrix(static_cast<size_t>(best[i]));
    } else {
#pragma GCC unroll 16
      for (int i = 0; i < 16; ++i) {
        uint64_t j4;  // the vertex's 4 joint indices, one load
        std::memcpy(&j4, j + 4 * i, sizeof j4);
        const float* wi = w + 4 * i;
        __m512 a = _mm512_mul_ps(_mm512_set1_ps(wi[0]), matrix(j4 & 0xFFFF));
        a = _mm512_fmadd_ps(_mm512_set1_ps(wi[1]), matrix((j4 >> 16) & 0xFFFF), a);
        a = _mm512_fmadd_ps(_mm512_set1_ps(wi[2]), matrix((j4 >> 32) & 0xFFFF), a);
        r[i] = _mm512_fmadd_ps(_mm512_set1_ps(wi[3]), matrix(j4 >> 48), a);
      }
    }
    __m512 m[12];
    transpose16x12(r, m);
    __m512 x, y, z;
    load_xyz<Partial>(P + 3 * v, count, x, y, z);
    store_xyz<Partial, Stream>(PO + 3 * v, count, row(m, 0, x, y, z, m[3]), row(m, 1, x, y, z, m[7]),
                               row(m, 2, x, y, z, m[11]));
    if (Normals) {
      load_xyz<Partial>(N + 3 * v, count, x, y, z);
      const __m512 zero = _mm512_setzero_ps();
      store_xyz<Partial, Stream>(NO + 3 * v, count, row(m, 0, x, y, z, zero), row(m, 1, x, y, z, zero),
                                 row(m, 2, x, y, z, zero));
    }
  }
};

template <bool Rigid, bool Normals>
ANIMKIT_AVX512 void skin4_avx512(const SkinMatrix* pal, size_t np, const uint16_t* J, const float* W, const float* P,
                                 const float* N, float* PO, float* NO, size_t begin, size_t end) {
  if (np > kTableJoints) {
    const Skin4<Rigid, Normals, false> k{pal, J, W, P, N, PO, NO};
    return run_steps(k, J, W, P, N, PO, NO, begin, end);
  }
  PadMatrix T[kTableJoints];
  _mm512_store_ps(T[0].m, _mm512_setzero_ps());  // an empty palette still has a (zero) entry for padded lanes
  for (size_t j = 0; j < np; ++j) _mm512_store_ps(T[j].m, _mm512_maskz_loadu_ps(0x0FFF, pal[j].m));
  const Skin4<Rigid, Normals, true> k{T, J, W, P, N, PO, NO};
  run_steps(k, J, W, P, N, PO, NO, begin, end);
}

}  // namespace

#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ANIMKIT_SKIN_AVX512

// The portable kernels (target_clones), whatever the CPU: the fallback of run(), and the reference
// the tests compare the AVX-512 kernel with.
static void run_scalar(const SkinningJob& job, size_t begin, size_t end) {
  const float* N = job.out_normals.empty() ? nullptr : job.in_normals.data();
  float* NO = job.out_normals.empty() ? nullptr : job.out_normals.data();
  const SkinMatrix* pal = job.palette.data();
  if (job.method == SkinningMethod::Rigid)
    rigid(pal, job.influences, job.joints.data(), job.weights.data(), job.in_positions.data(), N,
          job.out_positions.data(), NO, begin, end);
  else if (job.influences == 4)
    lbs4(pal, job.joints.data(), job.weights.data(), job.in_positions.data(), N, job.out_positions.data(), NO, begin,
         end);
  else
    lbs_any(pal, job.influences, job.joints.data(), job.weights.data(), job.in_positions.data(), N,
            job.out_positions.data(), NO, begin, end);
}

bool detail::run_skinning_scalar(const SkinningJob& job, size_t begin, size_t end) {
  if (!sizes_ok(job, nullptr)) return false;
  end = std::min(end, job.vertex_count());
  if (begin < end) run_scalar(job, begin, end);
  return true;
}

bool SkinningJob::run(size_t begin, size_t end) const {
  if (!sizes_ok(*this, nullptr)) return false;
  end = std::min(end, vertex_count());
  if (begin >= end) return true;
#ifdef ANIMKIT_SKIN_AVX512
  // The choice depends only on the job and the CPU, never on the range, so any split of a mesh
  // into ranges gives bit-identical results.
  if (influences == 4 && detail::avx512::have_avx512()) {
    const float* N = out_normals.empty() ? nullptr : in_normals.data();
    float* NO = out_normals.empty() ? nullptr : out_normals.data();
    const bool rigid_method = method == SkinningMethod::Rigid;
    auto* kernel = rigid_method ? (N ? &skin4_avx512<true, true> : &skin4_avx512<true, false>)
                                : (N ? &skin4_avx512<false, true> : &skin4_avx512<false, false>);
    kernel(palette.data(), palette.size(), joints.data(), weights.data(), in_positions.data(), N, out_positions.data(),
           NO, begin, end);
    return true;
  }
#endif
  run_scalar(*this, begin, end);
  return true;
}

bool run_parallel(const SkinningJob& job, int threads) {
  if (!sizes_ok(job, nullptr)) return false;
  const size_t n = job.vertex_count();
  threads = resolve_thread_count(threads);
  if (threads == 1 || n < 4096) return job.validate() && job.run();
  // The joint indices of every range are checked (over the threads too) before any range is
  // skinned: the job is fully validated before any output is written.
  const size_t K = static_cast<size_t>(job.influences);
  return parallel_check_then_run(
      n, threads, 2048, [&](size_t b, size_t e) { return joints_ok(job, b * K, (e - b) * K); },
      [&](size_t b, size_t e) { job.run(b, e); });
}

}  // namespace animkit
