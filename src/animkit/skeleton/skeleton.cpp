#include "animkit/skeleton/skeleton.h"

#include "animkit/core/multiversion.h"

#include <cassert>
#include <cstdint>
#include <cstring>

#include "animkit/core/error.h"

#ifdef ANIMKIT_HAVE_AVX512_KERNELS
#include <immintrin.h>
#endif

namespace animkit {

int Skeleton::find(std::string_view name) const {
  for (int j = 0; j < size(); ++j)
    if (names[j] == name) return j;
  return -1;
}

void Skeleton::validate() const {
  if (names.size() != parents.size() || rest.size() != parents.size())
    throw InputError("", "skeleton", "parents, names and rest pose have different sizes");
  for (int j = 0; j < size(); ++j)
    if (parents[j] < -1 || parents[j] >= j)
      throw InputError("", "joint " + std::to_string(j) + " (" + names[j] + ")",
                       "parent " + std::to_string(parents[j]) + " does not precede it");
}

int Skeleton::add_joint(std::string name, int parent, const Transform& local) {
  assert(parent >= -1 && parent < size());
  parents.push_back(parent);
  names.push_back(std::move(name));
  rest.push_back(local);
  return size() - 1;
}

namespace {

ANIMKIT_CLONES
void local_matrices_portable(std::span<const Transform> locals, std::span<Mat4> out) {
  for (size_t j = 0; j < locals.size(); ++j)
    out[j] = trs_matrix(locals[j].translation, locals[j].rotation, locals[j].scale);
}

// True when the bottom row is exactly (+0, +0, +0, 1), as for every TRS matrix (compared as
// bit patterns: branch-free integer ops; a -0 merely takes the general path).
inline bool is_affine(const Mat4& m) {
  uint32_t b[4];
  std::memcpy(&b[0], &m.coeffRef(3, 0), 4);
  std::memcpy(&b[1], &m.coeffRef(3, 1), 4);
  std::memcpy(&b[2], &m.coeffRef(3, 2), 4);
  std::memcpy(&b[3], &m.coeffRef(3, 3), 4);
  return ((b[0] | b[1] | b[2]) | (b[3] ^ 0x3f800000u)) == 0;
}

// Multiversioned like the skinning kernels: the AVX2/AVX-512 clones broadcast from memory and
// fuse the multiply-adds, which about halves the instruction count per joint.

ANIMKIT_CLONES
void local_to_model_portable(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models) {
  for (size_t j = 0; j < parents.size(); ++j) {
    const int p = parents[j];
    if (p < 0) {
      models[j] = locals[j];
      continue;
    }
    const Mat4& P = models[p];
    const Mat4& L = locals[j];
    if (is_affine(P) && is_affine(L)) {
      // Affine · affine: the bottom row of L is (0, 0, 0, 1), so each column of the product
      // needs three (linear part) or three plus one (translation) column terms instead of four
      // multiply-adds, and the bottom row of the result is (0, 0, 0, 1) (set explicitly: the sums
      // give −0 for negative entries, which would send the children down the general path).
      // This is on the FK dependency chain (a child waits for its parent), so the sums are
      // paired to shorten it.
      Mat4& R = models[j];
      const Eigen::Vector4f p0 = P.col(0), p1 = P.col(1), p2 = P.col(2), p3 = P.col(3);
      for (int c = 0; c < 3; ++c) R.col(c) = (p0 * L(0, c) + p1 * L(1, c)) + p2 * L(2, c);
      R.col(3) = (p0 * L(0, 3) + p1 * L(1, 3)) + (p2 * L(2, 3) + p3);
      R(3, 0) = R(3, 1) = R(3, 2) = 0;
      R(3, 3) = 1;
    } else {
      models[j].noalias() = P * L;
    }
  }
}

#ifdef ANIMKIT_HAVE_AVX512_KERNELS
// AVX-512: one joint's 4×4 matrix is one zmm (16 floats, column-major).

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// T·R·S, one joint per zmm: each rotation entry is (a1·b1)·k + (a2·b2)·k' + base, where a1, b1,
// a2, b2 are permutes of (x, y, z, w) (e.g. (0,0): −2·yy − 2·zz + 1, (1,0): 2·xy + 2·wz), times
// the column's scale; the translation is merged into lanes 12-14 with a masked broadcast. The
// bottom row comes out exactly (+0, +0, +0, 1): k = k' = base = 0 there (1 in lane 15) and the
// scale lanes read (sx, sy, sz, 1).
ANIMKIT_TARGET_AVX512
void local_matrices_avx512(const Transform* in, size_t n, Mat4* out) {
  // Matrix lane 4c + r; components x = 0, y = 1, z = 2, w = 3.
  //   (0,0) 1−2yy−2zz  (1,0) 2xy+2wz    (2,0) 2zx−2wy
  //   (0,1) 2xy−2wz    (1,1) 1−2xx−2zz  (2,1) 2yz+2wx
  //   (0,2) 2zx+2wy    (1,2) 2yz−2wx    (2,2) 1−2xx−2yy
  const __m512i a1 = _mm512_setr_epi32(1, 0, 2, 0, 0, 0, 1, 0, 2, 1, 0, 0, 0, 0, 0, 0);
  const __m512i b1 = _mm512_setr_epi32(1, 1, 0, 0, 1, 0, 2, 0, 0, 2, 0, 0, 0, 0, 0, 0);
  const __m512i a2 = _mm512_setr_epi32(2, 3, 3, 0, 3, 2, 3, 0, 3, 3, 1, 0, 0, 0, 0, 0);
  const __m512i b2 = _mm512_setr_epi32(2, 2, 1, 0, 2, 2, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0);
  const __m512 k1 = _mm512_setr_ps(-2, 2, 2, 0, 2, -2, 2, 0, 2, 2, -2, 0, 0, 0, 0, 0);
  const __m512 k2 = _mm512_setr_ps(-2, 2, -2, 0, -2, -2, 2, 0, 2, -2, -2, 0, 0, 0, 0, 0);
  const __m512 base = _mm512_setr_ps(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1);
  const __m512i is = _mm512_setr_epi32(0, 0, 0, 3, 1, 1, 1, 3, 2, 2, 2, 3, 3, 3, 3, 3);
  const __m128 ones = _mm_set1_ps(1.0f);
  for (size_t j = 0; j < n; ++j) {
    const Transform& x = in[j];
    const __m512 q = _mm512_broadcast_f32x4(_mm_loadu_ps(x.rotation.coeffs().data()));
    const __m128 s = _mm_mask_loadu_ps(ones, 0x7, x.scale.data());  // sx sy sz 1
    const __m512 p1 = _mm512_mul_ps(_mm512_permutexvar_ps(a1, q), _mm512_permutexvar_ps(b1, q));
    const __m512 p2 = _mm512_mul_ps(_mm512_permutexvar_ps(a2, q), _mm512_permutexvar_ps(b2, q));
    __m512 m = _mm512_fmadd_ps(p1, k1, _mm512_fmadd_ps(p2, k2, base));
    m = _mm512_mul_ps(m, _mm512_permutexvar_ps(is, _mm512_castps128_ps512(s)));
    m = _mm512_mask_broadcast_f32x4(m, 0x7000, _mm_maskz_loadu_ps(0x7, x.translation.data()));
    _mm512_storeu_ps(out[j].data(), m);
  }
}

// A · B with A read from memory (its columns broadcast to the four 128-bit parts) and B in a
// register (each element broadcast across its column): the sum over k of column k of A times
// row k of B, four terms paired to shorten the dependency on A. The general 4×4 product, so no
// affine test is needed; for affine inputs the bottom row comes out exactly (0, 0, 0, 1).
ANIMKIT_TARGET_AVX512 __attribute__((always_inline)) inline __m512 mul4x4(const float* A, __m512 B) {
  const __m512 a = _mm512_mul_ps(_mm512_broadcast_f32x4(_mm_loadu_ps(A)), _mm512_permute_ps(B, 0x00));
  const __m512 b = _mm512_mul_ps(_mm512_broadcast_f32x4(_mm_loadu_ps(A + 8)), _mm512_permute_ps(B, 0xAA));
  const __m512 ab = _mm512_fmadd_ps(_mm512_broadcast_f32x4(_mm_loadu_ps(A + 4)), _mm512_permute_ps(B, 0x55), a);
  const __m512 cd = _mm512_fmadd_ps(_mm512_broadcast_f32x4(_mm_loadu_ps(A + 12)), _mm512_permute_ps(B, 0xFF), b);
  return _mm512_add_ps(ab, cd);
}

// FK is a chain of dependent products (a child waits for its parent's model matrix to be
// computed and stored), so its time is the hierarchy depth × the latency of one product. Two
// levels per step halve that: model[j] = model[grandparent] · (local[parent] · local[j]),
// where the bracket does not depend on the chain and overlaps with it. It costs a second
// product per joint, which the core has the throughput for. (Associating the product
// differently changes results by float rounding only.)
ANIMKIT_TARGET_AVX512
void local_to_model_avx512(const int* parents, size_t n, const Mat4* locals, Mat4* models) {
  for (size_t j = 0; j < n; ++j) {
    const __m512 L = _mm512_loadu_ps(locals[j].data());
    const int p = parents[j];
    if (p < 0) {
      _mm512_storeu_ps(models[j].data(), L);
      continue;
    }
    const int g = parents[p];
    const __m512 LL = mul4x4(locals[p].data(), L);  // = model[j] when the parent is a root
    _mm512_storeu_ps(models[j].data(), g < 0 ? LL : mul4x4(models[g].data(), LL));
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif  // ANIMKIT_HAVE_AVX512_KERNELS

}  // namespace

namespace detail {
bool fk_uses_avx512() {
#ifdef ANIMKIT_HAVE_AVX512_KERNELS
  return cpu_has_avx512();
#else
  return false;
#endif
}

void local_matrices_with(std::span<const Transform> locals, std::span<Mat4> out, bool avx512) {
  assert(out.size() >= locals.size());
#ifdef ANIMKIT_HAVE_AVX512_KERNELS
  if (avx512 && cpu_has_avx512()) return local_matrices_avx512(locals.data(), locals.size(), out.data());
#endif
  local_matrices_portable(locals, out);
}

void local_to_model_with(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models,
                         bool avx512) {
  assert(locals.size() >= parents.size() && models.size() >= parents.size());
#ifdef ANIMKIT_HAVE_AVX512_KERNELS
  if (avx512 && cpu_has_avx512())
    return local_to_model_avx512(parents.data(), parents.size(), locals.data(), models.data());
#endif
  local_to_model_portable(parents, locals, models);
}
}  // namespace detail

void local_matrices(std::span<const Transform> locals, std::span<Mat4> out) {
  detail::local_matrices_with(locals, out, true);
}

void local_to_model(std::span<const int> parents, std::span<const Mat4> locals, std::span<Mat4> models) {
  detail::local_to_model_with(parents, locals, models, true);
}

std::vector<Mat4> rest_model_matrices(const Skeleton& skeleton) {
  std::vector<Mat4> locals(skeleton.size()), models(skeleton.size());
  local_matrices(skeleton.rest, locals);
  local_to_model(skeleton.parents, locals, models);
  return models;
}

}  // namespace animkit
