#include "animkit/deform/dual_quaternion_skinning.h"

#include "animkit/core/multiversion.h"

#include "animkit/deform/skin_buffers.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <atomic>
#include <barrier>
#include <cmath>
#include <thread>
#include <vector>

namespace animkit {

// Built for AVX-512, AVX2+FMA and baseline x86-64, chosen at load time, as the LBS kernels are.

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

bool DualQuatSkinningJob::Validate(std::string* why, bool check_joint_indices) const {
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
#define ANIMKIT_DQS_ROTATE(px, py, pz)                                                                   \
  {                                                                                                      \
    const float cx = ry * pz - rz * py + rw * px, cy = rz * px - rx * pz + rw * py,                      \
                cz = rx * py - ry * px + rw * pz;                                                        \
    const float ox = px + 2 * (ry * cz - rz * cy), oy = py + 2 * (rz * cx - rx * cz),                    \
                oz = pz + 2 * (rx * cy - ry * cx);                                                       \
    px = ox, py = oy, pz = oz;                                                                           \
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
        const float na = c00 * a + c01 * c + c02 * e, nc = c10 * a + c11 * c + c12 * e, ne = c20 * a + c21 * c + c22 * e;
        a = na, c = nc, e = ne;
      }
      ANIMKIT_DQS_ROTATE(a, c, e)
      NO[3 * v] = a, NO[3 * v + 1] = c, NO[3 * v + 2] = e;
    }
#undef ANIMKIT_DQS_ROTATE
  }
}

// Rigid joints, 4 influences (the common case): straight-line code over flat arrays. GCC 12
// still keeps it scalar (its cost model rejects the palette gathers); a hand-vectorised
// kernel like the LBS one (palette tables in registers) is the next step for speed.
ANIMKIT_CLONES static void dqs4(const float* __restrict pal, const uint16_t* __restrict J,
                                    const float* __restrict W, const float* __restrict P, const float* __restrict N,
                                    float* __restrict PO, float* __restrict NO, size_t begin, size_t end) {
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

bool DualQuatSkinningJob::Run(size_t begin, size_t end) const {
  if (!sizes_ok(*this, nullptr)) return false;
  end = std::min(end, vertex_count());
  if (begin >= end) return true;
  const float* N = out_normals.empty() ? nullptr : in_normals.data();
  float* NO = out_normals.empty() ? nullptr : out_normals.data();
  static_assert(sizeof(DualQuat) == 8 * sizeof(float));
  if (stretch.empty() && influences == 4) {
    dqs4(reinterpret_cast<const float*>(palette.data()), joints.data(), weights.data(), in_positions.data(), N,
         out_positions.data(), NO, begin, end);
    return true;
  }
  auto* kernel = stretch.empty() ? (influences == 4 ? &dqs<false, 4> : &dqs<false, 0>)
                                 : (influences == 4 ? &dqs<true, 4> : &dqs<true, 0>);
  kernel(palette.data(), stretch.empty() ? nullptr : stretch.data(), influences, joints.data(), weights.data(),
         in_positions.data(), N, out_positions.data(), NO, begin, end);
  return true;
}

bool run_parallel(const DualQuatSkinningJob& job, int threads) {
  if (!job.Validate()) return false;
  const size_t n = job.vertex_count();
  threads = std::max(1, threads);
  if (threads == 1 || n < 4096) return job.Run();
  const size_t chunk = (n + threads - 1) / threads;
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i)
    pool.emplace_back([&, i] { job.Run(std::min(n, i * chunk), std::min(n, (i + 1) * chunk)); });
  job.Run(0, std::min(n, chunk));
  for (auto& t : pool) t.join();
  return true;
}

}  // namespace animkit
