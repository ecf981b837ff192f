#include "animkit/deform/skinning.h"

#include <algorithm>
#include <cassert>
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

static bool overlaps(std::span<const float> a, std::span<float> b) {
  if (a.empty() || b.empty()) return false;
  const float* a0 = a.data(); const float* a1 = a0 + a.size();
  const float* b0 = b.data(); const float* b1 = b0 + b.size();
  return a0 < b1 && b0 < a1;
}

bool SkinningJob::Validate(std::string* why, bool check_joint_indices) const {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (influences <= 0) return fail("influences must be positive");
  if (in_positions.size() % 3) return fail("positions are not a multiple of 3 floats");
  const size_t n = vertex_count();
  if (out_positions.size() != in_positions.size()) return fail("output positions size differs from input");
  if (joints.size() != n * influences || weights.size() != n * influences)
    return fail("joints/weights size is not vertex_count × influences");
  if (!out_normals.empty() && in_normals.size() != in_positions.size()) return fail("normals size differs from positions");
  if (!out_normals.empty() && out_normals.size() != in_normals.size()) return fail("output normals size differs from input");
  if (overlaps(in_positions, out_positions) || overlaps(in_normals, out_normals) ||
      overlaps(in_positions, out_normals) || overlaps(in_normals, out_positions))
    return fail("input and output buffers overlap");
  if (!check_joint_indices) return true;
  const size_t np = palette.size();
  for (uint16_t j : joints)
    if (j >= np) return fail("a joint index is outside the palette");
  return true;
}

// The kernels. target_clones builds each for AVX-512, AVX2+FMA and baseline x86-64 and picks
// one at load time from the CPU's features, so one binary runs everywhere and uses 512-bit
// vectors where they exist (never -march=native).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(ANIMKIT_NO_MULTIVERSION)
#define ANIMKIT_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ANIMKIT_CLONES
#endif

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

bool SkinningJob::Run(size_t begin, size_t end) const {
  if (!Validate(nullptr, false)) return false;
  end = std::min(end, vertex_count());
  if (begin >= end) return true;
  const float* N = out_normals.empty() ? nullptr : in_normals.data();
  float* NO = out_normals.empty() ? nullptr : out_normals.data();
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
  if (!job.Validate()) return false;
  const size_t n = job.vertex_count();
  threads = std::max(1, threads);
  if (threads == 1 || n < 4096) return job.Run();
  std::vector<std::thread> pool;
  const size_t chunk = (n + threads - 1) / threads;
  for (int i = 1; i < threads; ++i)
    pool.emplace_back([&job, i, chunk, n] { job.Run(std::min(n, i * chunk), std::min(n, (i + 1) * chunk)); });
  job.Run(0, std::min(n, chunk));
  for (auto& t : pool) t.join();
  return true;
}

}  // namespace animkit
