#include "animkit/deform/dual_quaternion_skinning.h"

#include "animkit/core/multiversion.h"
#include "animkit/core/parallel.h"

#include "animkit/deform/skin_buffers.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <atomic>
#include <barrier>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

namespace animkit {

// The portable kernels are built for AVX-512, AVX2+FMA and baseline x86-64 (target_clones),
// chosen at load time, as the LBS ones are; the AVX-512 kernel for rigid 4-influence jobs is
// chosen at run time.

bool dual_quaternion_palette(std::span<const SkinMatrix> matrices, std::span<DualQuat> out,
                             std::span<StretchMatrix> stretch, bool* non_rigid, std::string* why) {
  bool any = false;
  if (out.size() < matrices.size() || (!stretch.empty() && stretch.size() < matrices.size())) {
    if (why) *why = "output palette is smaller than the input";
    return false;
  }
  for (size_t j = 0; j < matrices.size(); ++j) {
    const float* m = matrices[j].m;
    Eigen::Matrix3d A;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(r, c) = m[4 * r + c];
    const Eigen::Vector3d t(m[3], m[7], m[11]);
    const double det = A.determinant();
    if (!A.allFinite() || !t.allFinite() || !(det > 0)) {
      if (why)
        *why = "skinning matrix " + std::to_string(j) +
               (det <= 0 ? " mirrors or collapses space (determinant ≤ 0): dual quaternions represent rotations only"
                         : " is not finite");
      return false;
    }
    // Polar decomposition A = R S from the SVD A = U Σ Vᵀ: R = U Vᵀ, S = V Σ Vᵀ (det > 0, so R
    // is a proper rotation).
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d U = svd.matrixU(), Vm = svd.matrixV();
    const Eigen::Matrix3d R = U * Vm.transpose();
    const Eigen::Matrix3d S = Vm * svd.singularValues().asDiagonal() * Vm.transpose();
    any |= (S - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-5;
    const Eigen::Quaterniond q(R);
    // Dual part q_d = ½ (t, 0) q_r.
    const Eigen::Quaterniond tq(0, t.x(), t.y(), t.z());
    const Eigen::Quaterniond d = tq * q;
    DualQuat& o = out[j];
    o.real[0] = float(q.x()), o.real[1] = float(q.y()), o.real[2] = float(q.z()), o.real[3] = float(q.w());
    o.dual[0] = float(0.5 * d.x()), o.dual[1] = float(0.5 * d.y()), o.dual[2] = float(0.5 * d.z()),
    o.dual[3] = float(0.5 * d.w());
    if (!stretch.empty())
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) stretch[j].m[3 * r + c] = float(S(r, c));
  }
  if (non_rigid) *non_rigid = any;
  return true;
}

static bool sizes_ok(const DualQuatSkinningJob& job, std::string* why) {
  if (!detail::skin_buffers_ok(job, why)) return false;
  if (!job.stretch.empty() && job.stretch.size() != job.palette.size()) {
    if (why) *why = "stretch must be empty or have one matrix per palette entry";
    return false;
  }
  return true;
}

static bool joints_ok(std::span<const uint16_t> joints, size_t palette) {
  return joints.empty() || detail::max_joint_index(joints) < palette;
}

bool DualQuatSkinningJob::validate(std::string* why, bool check_joint_indices) const {
  if (!sizes_ok(*this, why)) return false;
  if (check_joint_indices && !joints_ok(joints, palette.size())) {
    if (why) *why = "a joint index is outside the palette";
    return false;
  }
  return true;
}

// The kernel: blend (with hemisphere alignment), normalise, transform. `Stretch` adds the
// linear blend of the stretch matrices in front (two-phase skinning).
// K is a template parameter (4, glTF's one set of influences, or 0: any count at run time) so
// the common case unrolls completely.
template <bool Stretch, int KFixed>
ANIMKIT_CLONES static void dqs(const DualQuat* __restrict pal, const StretchMatrix* __restrict st, int k_runtime,
                               const uint16_t* __restrict J, const float* __restrict W, const float* __restrict P,
                               const float* __restrict N, float* __restrict PO, float* __restrict NO, size_t begin,
                               size_t end) {
  const int K = KFixed ? KFixed : k_runtime;
  for (size_t v = begin; v < end; ++v) {
    const uint16_t* j = J + K * v;
    const float* w = W + K * v;
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (w[k] > w[best]) best = k;
    const float* q0 = pal[j[best]].real;
    float b[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    float s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    for (int k = 0; k < K; ++k) {
      const DualQuat& d = pal[j[k]];
      const float dot = d.real[0] * q0[0] + d.real[1] * q0[1] + d.real[2] * q0[2] + d.real[3] * q0[3];
      const float wk = dot < 0 ? -w[k] : w[k];
      for (int i = 0; i < 4; ++i) b[i] += wk * d.real[i];
      for (int i = 0; i < 4; ++i) b[4 + i] += wk * d.dual[i];
      if constexpr (Stretch)
        for (int i = 0; i < 9; ++i) s[i] += w[k] * st[j[k]].m[i];
    }
    const float inv = 1.0f / std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
    const float rx = b[0] * inv, ry = b[1] * inv, rz = b[2] * inv, rw = b[3] * inv;
    const float dx = b[4] * inv, dy = b[5] * inv, dz = b[6] * inv, dw = b[7] * inv;
    // Translation t = 2 (r_w d_v − d_w r_v + r_v × d_v) (Kavan et al. 2008, eq. for the
    // normalised blend).
    const float tx = 2 * (rw * dx - dw * rx + (ry * dz - rz * dy));
    const float ty = 2 * (rw * dy - dw * ry + (rz * dx - rx * dz));
    const float tz = 2 * (rw * dz - dw * rz + (rx * dy - ry * dx));
    float x = P[3 * v], y = P[3 * v + 1], z = P[3 * v + 2];
    if constexpr (Stretch) {
      const float sx = s[0] * x + s[1] * y + s[2] * z, sy = s[3] * x + s[4] * y + s[5] * z,
                  sz = s[6] * x + s[7] * y + s[8] * z;
      x = sx, y = sy, z = sz;
    }
    // Rotation p + 2 r_v × (r_v × p + r_w p).
#define ANIMKIT_DQS_ROTATE(px, py, pz)                                                                                \
  {                                                                                                                   \
    const float cx = ry * pz - rz * py + rw * px, cy = rz * px - rx * pz + rw * py, cz = rx * py - ry * px + rw * pz; \
    const float ox = px + 2 * (ry * cz - rz * cy), oy = py + 2 * (rz * cx - rx * cz),                                 \
                oz = pz + 2 * (rx * cy - ry * cx);                                                                    \
    px = ox, py = oy, pz = oz;                                                                                        \
  }
    ANIMKIT_DQS_ROTATE(x, y, z)
    PO[3 * v] = x + tx, PO[3 * v + 1] = y + ty, PO[3 * v + 2] = z + tz;
    if (N) {
      float a = N[3 * v], c = N[3 * v + 1], e = N[3 * v + 2];
      if constexpr (Stretch) {
        // Normals transform by the inverse transpose; the cofactor matrix is that up to the
        // (positive) determinant, which renormalisation removes. S is symmetric, so this is
        // cof(S) · n.
        const float c00 = s[4] * s[8] - s[5] * s[7], c01 = s[5] * s[6] - s[3] * s[8], c02 = s[3] * s[7] - s[4] * s[6];
        const float c10 = s[2] * s[7] - s[1] * s[8], c11 = s[0] * s[8] - s[2] * s[6], c12 = s[1] * s[6] - s[0] * s[7];
        const float c20 = s[1] * s[5] - s[2] * s[4], c21 = s[2] * s[3] - s[0] * s[5], c22 = s[0] * s[4] - s[1] * s[3];
        const float na = c00 * a + c01 * c + c02 * e, nc = c10 * a + c11 * c + c12 * e,
                    ne = c20 * a + c21 * c + c22 * e;
        a = na, c = nc, e = ne;
      }
      ANIMKIT_DQS_ROTATE(a, c, e)
      NO[3 * v] = a, NO[3 * v + 1] = c, NO[3 * v + 2] = e;
    }
#undef ANIMKIT_DQS_ROTATE
  }
}

// Rigid joints, 4 influences (the common case): straight-line code over flat arrays. GCC 12
// keeps it scalar (its cost model rejects the palette gathers), so on AVX-512 CPUs run() uses the
// hand-written kernel below instead (palettes of up to 64 joints); this is the fallback and the
// reference.
ANIMKIT_CLONES static void dqs4(const float* __restrict pal, const uint16_t* __restrict J, const float* __restrict W,
                                const float* __restrict P, const float* __restrict N, float* __restrict PO,
                                float* __restrict NO, size_t begin, size_t end) {
  for (size_t v = begin; v < end; ++v) {
    const float w0 = W[4 * v], w1 = W[4 * v + 1], w2 = W[4 * v + 2], w3 = W[4 * v + 3];
    const float* q0 = pal + 8 * J[4 * v];
    const float* q1 = pal + 8 * J[4 * v + 1];
    const float* q2 = pal + 8 * J[4 * v + 2];
    const float* q3 = pal + 8 * J[4 * v + 3];
    // The heaviest influence (ties: the first) sets the hemisphere.
    float wb = w0;
    float h0 = q0[0], h1 = q0[1], h2 = q0[2], h3 = q0[3];
    if (w1 > wb) wb = w1, h0 = q1[0], h1 = q1[1], h2 = q1[2], h3 = q1[3];
    if (w2 > wb) wb = w2, h0 = q2[0], h1 = q2[1], h2 = q2[2], h3 = q2[3];
    if (w3 > wb) wb = w3, h0 = q3[0], h1 = q3[1], h2 = q3[2], h3 = q3[3];
    const float s0 = (q0[0] * h0 + q0[1] * h1 + q0[2] * h2 + q0[3] * h3) < 0 ? -w0 : w0;
    const float s1 = (q1[0] * h0 + q1[1] * h1 + q1[2] * h2 + q1[3] * h3) < 0 ? -w1 : w1;
    const float s2 = (q2[0] * h0 + q2[1] * h1 + q2[2] * h2 + q2[3] * h3) < 0 ? -w2 : w2;
    const float s3 = (q3[0] * h0 + q3[1] * h1 + q3[2] * h2 + q3[3] * h3) < 0 ? -w3 : w3;
    float b[8];
    for (int i = 0; i < 8; ++i) b[i] = s0 * q0[i] + s1 * q1[i] + s2 * q2[i] + s3 * q3[i];
    const float inv = 1.0f / std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
    const float rx = b[0] * inv, ry = b[1] * inv, rz = b[2] * inv, rw = b[3] * inv;
    const float dx = b[4] * inv, dy = b[5] * inv, dz = b[6] * inv, dw = b[7] * inv;
    const float tx = 2 * (rw * dx - dw * rx + (ry * dz - rz * dy));
    const float ty = 2 * (rw * dy - dw * ry + (rz * dx - rx * dz));
    const float tz = 2 * (rw * dz - dw * rz + (rx * dy - ry * dx));
    {
      const float px = P[3 * v], py = P[3 * v + 1], pz = P[3 * v + 2];
      const float cx = ry * pz - rz * py + rw * px, cy = rz * px - rx * pz + rw * py, cz = rx * py - ry * px + rw * pz;
      PO[3 * v] = px + 2 * (ry * cz - rz * cy) + tx;
      PO[3 * v + 1] = py + 2 * (rz * cx - rx * cz) + ty;
      PO[3 * v + 2] = pz + 2 * (rx * cy - ry * cx) + tz;
    }
    if (N) {
      const float px = N[3 * v], py = N[3 * v + 1], pz = N[3 * v + 2];
      const float cx = ry * pz - rz * py + rw * px, cy = rz * px - rx * pz + rw * py, cz = rx * py - ry * px + rw * pz;
      NO[3 * v] = px + 2 * (ry * cz - rz * cy);
      NO[3 * v + 1] = py + 2 * (rz * cx - rx * cz);
      NO[3 * v + 2] = pz + 2 * (rx * cy - ry * cx);
    }
  }
}

#ifdef ANIMKIT_SKIN_AVX512
// ---------------------------------------------------------------------------------------------
// AVX-512 kernel for rigid joints, 4 influences, palettes of up to 64 joints, chosen at run
// time like the LBS one (same results as dqs4 to float rounding).
//
// 16 vertices per step. The hemisphere test of dqs4 (dot(real_k, real_heaviest) < 0: flip w_k)
// depends only on the pair of joints, so Run first tabulates it for the palette: bit k of
// flip[b] says whether joint k's rotation is in the other hemisphere from joint b's (a 64×64
// bit table, 4096 dot products, ~1 µs). Per step: joints and weights go SoA, the heaviest
// slot's joint per lane is picked, its flip row fetched (two 8-lane qword gathers) and each
// slot's weight sign-flipped where its joint's bit is set (variable shifts and tests). The blend
// then runs per vertex, AoS: each dual quaternion is one ymm (8 floats), so a vertex's blend is
// 4 ymm loads, 4 broadcast signed weights, a multiply and 3 FMAs; a 16×8 in-register
// transpose gives one vector per component, and normalisation (exact sqrt and divide, as the
// scalar code), the translation and the rotations of positions and normals run SoA.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace {

using namespace detail::avx512;

constexpr size_t kDqsTableJoints = 64;  // the flip rows are 64-bit masks

struct alignas(64) DqsTables {
  float dq[kDqsTableJoints][8];    // real xyzw, dual xyzw; 32-byte aligned rows
  uint64_t flip[kDqsTableJoints];  // bit k of flip[b]: dot(real_k, real_b) < 0
};

// The palette's dual quaternions and the hemisphere table. The dot products are the scalar
// kernel's expression (joint k's real part · the heaviest joint's), evaluated the same way.
ANIMKIT_AVX512 void build_dqs_tables(const DualQuat* pal, size_t np, DqsTables& t) {
  std::memset(t.dq[0], 0, sizeof t.dq[0]);  // an empty palette still has a (zero) entry for padded lanes
  for (size_t j = 0; j < np; ++j) std::memcpy(t.dq[j], &pal[j], sizeof t.dq[j]);
  alignas(64) float r[4][kDqsTableJoints] = {};  // SoA real parts
  for (size_t j = 0; j < np; ++j)
    for (int c = 0; c < 4; ++c) r[c][j] = pal[j].real[c];
  for (size_t b = 0; b < np; ++b) {
    uint64_t bits = 0;
    for (size_t k0 = 0; k0 < np; k0 += 16) {
      __m512 d = _mm512_mul_ps(_mm512_load_ps(&r[0][k0]), _mm512_set1_ps(r[0][b]));
      d = _mm512_fmadd_ps(_mm512_load_ps(&r[1][k0]), _mm512_set1_ps(r[1][b]), d);
      d = _mm512_fmadd_ps(_mm512_load_ps(&r[2][k0]), _mm512_set1_ps(r[2][b]), d);
      d = _mm512_fmadd_ps(_mm512_load_ps(&r[3][k0]), _mm512_set1_ps(r[3][b]), d);
      bits |= uint64_t(_mm512_cmp_ps_mask(d, _mm512_setzero_ps(), _CMP_LT_OQ)) << k0;
    }
    t.flip[b] = bits;
  }
}

// b[v] (8 components of vertex v) → q[c] (component c of vertex v in lane v).
ANIMKIT_AVX512 inline void transpose16x8(const __m256* b, __m512* q) {
  __m512 z[8];  // z[i] = b[i] | b[i + 4], z[4 + i] = b[8 + i] | b[12 + i]: the order that comes out right
  for (int i = 0; i < 4; ++i) {
    z[i] = _mm512_insertf32x8(_mm512_castps256_ps512(b[i]), b[i + 4], 1);
    z[4 + i] = _mm512_insertf32x8(_mm512_castps256_ps512(b[8 + i]), b[12 + i], 1);
  }
  __m512 t[2][4];  // t[h][c]: 128-bit lanes 0, 2 hold component c, lanes 1, 3 component c + 4
  for (int h = 0; h < 2; ++h) {
    const __m512 a0 = _mm512_unpacklo_ps(z[4 * h], z[4 * h + 1]), a1 = _mm512_unpackhi_ps(z[4 * h], z[4 * h + 1]);
    const __m512 a2 = _mm512_unpacklo_ps(z[4 * h + 2], z[4 * h + 3]),
                 a3 = _mm512_unpackhi_ps(z[4 * h + 2], z[4 * h + 3]);
    t[h][0] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a0), _mm512_castps_pd(a2)));
    t[h][1] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a0), _mm512_castps_pd(a2)));
    t[h][2] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a1), _mm512_castps_pd(a3)));
    t[h][3] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a1), _mm512_castps_pd(a3)));
  }
  for (int c = 0; c < 4; ++c) {
    q[c] = _mm512_shuffle_f32x4(t[0][c], t[1][c], _MM_SHUFFLE(2, 0, 2, 0));
    q[c + 4] = _mm512_shuffle_f32x4(t[0][c], t[1][c], _MM_SHUFFLE(3, 1, 3, 1));
  }
}

// p + 2 r_v × (r_v × p + r_w p), SoA (dqs4's rotation).
ANIMKIT_AVX512 inline void rotate(const __m512* r, __m512& x, __m512& y, __m512& z) {
  const __m512 cx = _mm512_fmadd_ps(r[3], x, _mm512_fmsub_ps(r[1], z, _mm512_mul_ps(r[2], y)));
  const __m512 cy = _mm512_fmadd_ps(r[3], y, _mm512_fmsub_ps(r[2], x, _mm512_mul_ps(r[0], z)));
  const __m512 cz = _mm512_fmadd_ps(r[3], z, _mm512_fmsub_ps(r[0], y, _mm512_mul_ps(r[1], x)));
  const __m512 two = _mm512_set1_ps(2.0f);
  x = _mm512_fmadd_ps(two, _mm512_fmsub_ps(r[1], cz, _mm512_mul_ps(r[2], cy)), x);
  y = _mm512_fmadd_ps(two, _mm512_fmsub_ps(r[2], cx, _mm512_mul_ps(r[0], cz)), y);
  z = _mm512_fmadd_ps(two, _mm512_fmsub_ps(r[0], cy, _mm512_mul_ps(r[1], cx)), z);
}

template <bool Normals>
struct Dqs4 {
  const DqsTables* t;
  const uint16_t* J;
  const float *W, *P, *N;
  float *PO, *NO;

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
    // Hemisphere alignment: flip w_k where joint k is on the other side from the heaviest.
    __m512i idx[4];
    __m512 wk[4];
    soa_joints_weights(j, w, idx, wk);
    const __m512i best = heaviest_joint(idx, wk);
    const long long* flip = reinterpret_cast<const long long*>(t->flip);
    const __m512i rows_lo = _mm512_i32gather_epi64(_mm512_castsi512_si256(best), flip, 8);
    const __m512i rows_hi = _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(best, 1), flip, 8);
    const __m512i one = _mm512_set1_epi64(1);
    const __m512 sign = _mm512_set1_ps(-0.0f);
    alignas(64) float sw[4][16];  // signed weights, read back per vertex as broadcasts
    for (int k = 0; k < 4; ++k) {
      const __m512i jl = _mm512_cvtepu32_epi64(_mm512_castsi512_si256(idx[k]));
      const __m512i jh = _mm512_cvtepu32_epi64(_mm512_extracti64x4_epi64(idx[k], 1));
      const __mmask8 fl = _mm512_test_epi64_mask(_mm512_srlv_epi64(rows_lo, jl), one);
      const __mmask8 fh = _mm512_test_epi64_mask(_mm512_srlv_epi64(rows_hi, jh), one);
      _mm512_store_ps(sw[k], _mm512_mask_xor_ps(wk[k], _mm512_kunpackb(fh, fl), wk[k], sign));
    }
    // Blend per vertex: Σ_k ±w_k dq_{j_k}, one ymm per dual quaternion.
    __m256 b[16];
#pragma GCC unroll 16
    for (int i = 0; i < 16; ++i) {
      uint64_t j4;
      std::memcpy(&j4, j + 4 * i, sizeof j4);
      __m256 a = _mm256_mul_ps(_mm256_set1_ps(sw[0][i]), _mm256_load_ps(t->dq[j4 & 0xFFFF]));
      a = _mm256_fmadd_ps(_mm256_set1_ps(sw[1][i]), _mm256_load_ps(t->dq[(j4 >> 16) & 0xFFFF]), a);
      a = _mm256_fmadd_ps(_mm256_set1_ps(sw[2][i]), _mm256_load_ps(t->dq[(j4 >> 32) & 0xFFFF]), a);
      b[i] = _mm256_fmadd_ps(_mm256_set1_ps(sw[3][i]), _mm256_load_ps(t->dq[j4 >> 48]), a);
    }
    __m512 q[8];
    transpose16x8(b, q);
    // Normalise by the real part's norm.
    __m512 n2 = _mm512_mul_ps(q[0], q[0]);
    n2 = _mm512_fmadd_ps(q[1], q[1], n2);
    n2 = _mm512_fmadd_ps(q[2], q[2], n2);
    n2 = _mm512_fmadd_ps(q[3], q[3], n2);
    const __m512 inv = _mm512_div_ps(_mm512_set1_ps(1.0f), _mm512_sqrt_ps(n2));
    __m512 r[4], d[4];
    for (int c = 0; c < 4; ++c) r[c] = _mm512_mul_ps(q[c], inv), d[c] = _mm512_mul_ps(q[4 + c], inv);
    // Translation t = 2 (r_w d_v − d_w r_v + r_v × d_v).
    const __m512 two = _mm512_set1_ps(2.0f);
    const __m512 tx = _mm512_mul_ps(two, _mm512_add_ps(_mm512_fmsub_ps(r[3], d[0], _mm512_mul_ps(d[3], r[0])),
                                                       _mm512_fmsub_ps(r[1], d[2], _mm512_mul_ps(r[2], d[1]))));
    const __m512 ty = _mm512_mul_ps(two, _mm512_add_ps(_mm512_fmsub_ps(r[3], d[1], _mm512_mul_ps(d[3], r[1])),
                                                       _mm512_fmsub_ps(r[2], d[0], _mm512_mul_ps(r[0], d[2]))));
    const __m512 tz = _mm512_mul_ps(two, _mm512_add_ps(_mm512_fmsub_ps(r[3], d[2], _mm512_mul_ps(d[3], r[2])),
                                                       _mm512_fmsub_ps(r[0], d[1], _mm512_mul_ps(r[1], d[0]))));
    __m512 x, y, z;
    load_xyz<Partial>(P + 3 * v, count, x, y, z);
    rotate(r, x, y, z);
    store_xyz<Partial, Stream>(PO + 3 * v, count, _mm512_add_ps(x, tx), _mm512_add_ps(y, ty), _mm512_add_ps(z, tz));
    if (Normals) {
      load_xyz<Partial>(N + 3 * v, count, x, y, z);
      rotate(r, x, y, z);
      store_xyz<Partial, Stream>(NO + 3 * v, count, x, y, z);
    }
  }
};

template <bool Normals>
ANIMKIT_AVX512 void dqs4_avx512(const DualQuat* pal, size_t np, const uint16_t* J, const float* W, const float* P,
                                const float* N, float* PO, float* NO, size_t begin, size_t end) {
  DqsTables t;
  build_dqs_tables(pal, np, t);
  const Dqs4<Normals> k{&t, J, W, P, N, PO, NO};
  run_steps(k, J, W, P, N, PO, NO, begin, end);
}

}  // namespace

#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ANIMKIT_SKIN_AVX512

// The portable (target_clones) kernels, whatever the CPU: the fallback of Run, and the
// reference the tests compare the AVX-512 kernel with.
static void run_scalar(const DualQuatSkinningJob& job, size_t begin, size_t end) {
  const float* N = job.out_normals.empty() ? nullptr : job.in_normals.data();
  float* NO = job.out_normals.empty() ? nullptr : job.out_normals.data();
  static_assert(sizeof(DualQuat) == 8 * sizeof(float));
  if (job.stretch.empty() && job.influences == 4) {
    dqs4(reinterpret_cast<const float*>(job.palette.data()), job.joints.data(), job.weights.data(),
         job.in_positions.data(), N, job.out_positions.data(), NO, begin, end);
    return;
  }
  auto* kernel = job.stretch.empty() ? (job.influences == 4 ? &dqs<false, 4> : &dqs<false, 0>)
                                     : (job.influences == 4 ? &dqs<true, 4> : &dqs<true, 0>);
  kernel(job.palette.data(), job.stretch.empty() ? nullptr : job.stretch.data(), job.influences, job.joints.data(),
         job.weights.data(), job.in_positions.data(), N, job.out_positions.data(), NO, begin, end);
}

bool detail::run_dual_quat_skinning_scalar(const DualQuatSkinningJob& job, size_t begin, size_t end) {
  if (!sizes_ok(job, nullptr)) return false;
  end = std::min(end, job.vertex_count());
  if (begin < end) run_scalar(job, begin, end);
  return true;
}

bool DualQuatSkinningJob::run(size_t begin, size_t end) const {
  if (!sizes_ok(*this, nullptr)) return false;
  end = std::min(end, vertex_count());
  if (begin >= end) return true;
#ifdef ANIMKIT_SKIN_AVX512
  // As for LBS, the choice depends only on the job and the CPU, never on the range.
  if (stretch.empty() && influences == 4 && palette.size() <= kDqsTableJoints && detail::avx512::have_avx512()) {
    const float* N = out_normals.empty() ? nullptr : in_normals.data();
    float* NO = out_normals.empty() ? nullptr : out_normals.data();
    (N ? &dqs4_avx512<true> : &dqs4_avx512<false>)(palette.data(), palette.size(), joints.data(), weights.data(),
                                                   in_positions.data(), N, out_positions.data(), NO, begin, end);
    return true;
  }
#endif
  run_scalar(*this, begin, end);
  return true;
}

bool run_parallel(const DualQuatSkinningJob& job, int threads) {
  if (!job.validate()) return false;
  const size_t n = job.vertex_count();
  threads = resolve_thread_count(threads);
  if (threads == 1 || n < 4096) return job.run();
  parallel_ranges(n, threads, 2048, [&](size_t b, size_t e) { job.run(b, e); });
  return true;
}

}  // namespace animkit
