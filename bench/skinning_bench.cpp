// Skinning throughput: linear blend skinning of a 2M-vertex mesh (4 influences, 64-joint
// palette, float), positions + normals, positions only, rigid skinning and dual quaternion
// skinning (the palette's rotations and translations), on one core (Run) and on all cores
// (run_parallel); LBS and rigid also on the first 4096 vertices alone (in cache: the kernel's
// compute time). A STREAM triad in the same binary measures the machine's memory bandwidth,
// and every skinning benchmark reports the fraction of it that it reaches;
// BM_LBS4_PositionsNormals_PairedWithTriad alternates the two within each iteration, for a
// fraction that does not depend on when the host's other tenants were busy.
//
// Counters (per benchmark):
//   ns_per_vertex      wall time / vertices
//   GB_per_s           bytes moved / wall time, counting each byte the kernel must read or
//                      write once (positions in/out, normals in/out, joints, weights: 72 B per
//                      vertex for LBS with normals), the same convention as STREAM (no
//                      write-allocate traffic counted)
//   fraction_of_triad  GB_per_s / triad GB/s measured with the same thread count
//
// Before timing, the library's kernels (whichever the CPU dispatches to: LBS, rigid, DQS) are
// checked against a scalar double-precision reference on the whole mesh (max abs diff ≤ 1e-5
// for positions and normals); the binary exits non-zero if they disagree.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "animkit/deform/dual_quaternion_skinning.h"
#include "animkit/deform/skinning.h"

namespace {

using namespace animkit;

constexpr size_t kVertices = size_t(2) << 20;  // 2M
constexpr int kJoints = 64;
constexpr int kInfluences = 4;

// 64-byte aligned, zero-initialised (first-touched) buffer.
template <class T>
struct Buffer {
  T* p = nullptr;
  size_t n = 0;
  explicit Buffer(size_t count) : n(count) {
    p = static_cast<T*>(std::aligned_alloc(64, (count * sizeof(T) + 63) / 64 * 64));
    if (!p) std::abort();
    std::memset(static_cast<void*>(p), 0, count * sizeof(T));
  }
  ~Buffer() { std::free(p); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  std::span<T> span() { return {p, n}; }
  std::span<const T> cspan() const { return {p, n}; }
};

struct Mesh {
  std::vector<SkinMatrix> palette;
  Buffer<uint16_t> joints{kVertices * kInfluences};
  Buffer<float> weights{kVertices * kInfluences};
  Buffer<float> pos{kVertices * 3}, nrm{kVertices * 3};
  Buffer<float> out_pos{kVertices * 3}, out_nrm{kVertices * 3};

  Mesh() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(-1, 1), pos01(0, 1);
    // Palette: rotation (random unit quaternion) · slight non-uniform scale + translation.
    palette.resize(kJoints);
    for (int j = 0; j < kJoints; ++j) {
      Quat q(u(rng), u(rng), u(rng), u(rng));
      q.normalize();
      const Vec3 t(u(rng), u(rng), u(rng));
      const Vec3 s(1 + 0.1f * u(rng), 1 + 0.1f * u(rng), 1 + 0.1f * u(rng));
      palette[j] = SkinMatrix::from(trs_matrix(t, q, s));
    }
    std::uniform_int_distribution<int> joint(0, kJoints - 1);
    for (size_t v = 0; v < kVertices; ++v) {
      float w[kInfluences], sum = 0;
      for (int k = 0; k < kInfluences; ++k) {
        joints.p[v * kInfluences + k] = static_cast<uint16_t>(joint(rng));
        w[k] = pos01(rng) + 1e-3f;
        sum += w[k];
      }
      for (int k = 0; k < kInfluences; ++k) weights.p[v * kInfluences + k] = w[k] / sum;
      Vec3 n(u(rng), u(rng), u(rng));
      n.normalize();
      for (int c = 0; c < 3; ++c) {
        pos.p[3 * v + c] = u(rng);
        nrm.p[3 * v + c] = n[c];
      }
    }
  }

  SkinningJob job(SkinningMethod method, bool normals) {
    SkinningJob j;
    j.method = method;
    j.palette = palette;
    j.influences = kInfluences;
    j.joints = joints.cspan();
    j.weights = weights.cspan();
    j.in_positions = pos.cspan();
    j.out_positions = out_pos.span();
    if (normals) {
      j.in_normals = nrm.cspan();
      j.out_normals = out_nrm.span();
    }
    return j;
  }
};

Mesh& mesh() {
  static Mesh m;
  return m;
}

// ---------------------------------------------------------------------------------------------
// STREAM triad: a[i] = b[i] + s·c[i] over three 64 MiB arrays of doubles.

constexpr size_t kTriadN = (size_t(64) << 20) / sizeof(double);

struct Triad {
  Buffer<double> a{kTriadN}, b{kTriadN}, c{kTriadN};
  Triad() {
    for (size_t i = 0; i < kTriadN; ++i) {
      b.p[i] = 1.0 + double(i % 7);
      c.p[i] = 2.0 - double(i % 5);
    }
  }
  static void kernel(double* __restrict a, const double* __restrict b, const double* __restrict c, double s,
                     size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) a[i] = b[i] + s * c[i];
  }
  void run(int threads) {
    const double s = 3.0;
    if (threads <= 1) return kernel(a.p, b.p, c.p, s, 0, kTriadN);
    std::vector<std::thread> pool;
    const size_t chunk = (kTriadN + threads - 1) / threads;
    for (int t = 1; t < threads; ++t)
      pool.emplace_back(
          [=, this] { kernel(a.p, b.p, c.p, s, std::min(kTriadN, t * chunk), std::min(kTriadN, (t + 1) * chunk)); });
    kernel(a.p, b.p, c.p, s, 0, chunk);
    for (auto& th : pool) th.join();
  }
  static constexpr double bytes() { return 3.0 * kTriadN * sizeof(double); }
};

Triad& triad() {
  static Triad t;
  return t;
}

// Best-of-N triad bandwidth in GB/s (10^9 B/s), measured once per thread count in main()
// before any benchmark runs, so fraction_of_triad does not depend on benchmark order or filter.
double g_triad_gbs[3] = {0, 0, 0};

double measure_triad(int threads) {
  Triad& t = triad();
  t.run(threads);  // warm-up (page faults are already done by the constructor)
  double best = 1e30;
  for (int rep = 0; rep < 10; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    t.run(threads);
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  benchmark::DoNotOptimize(t.a.p);
  return Triad::bytes() / best * 1e-9;
}

void BM_StreamTriad(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  Triad& t = triad();
  for (auto _ : state) {
    t.run(threads);
    benchmark::DoNotOptimize(t.a.p);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * Triad::bytes()));
  state.counters["GB_per_s"] =
      benchmark::Counter(Triad::bytes() * 1e-9 * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["ns_per_element"] = benchmark::Counter(double(kTriadN) * state.iterations() * 1e-9,
                                                        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_StreamTriad)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// Skinning.

double bytes_per_vertex(SkinningMethod method, bool normals) {
  double b = kInfluences * (sizeof(uint16_t) + sizeof(float));  // joints + weights
  b += 2 * 3 * sizeof(float);                                   // positions in + out
  if (normals) b += 2 * 3 * sizeof(float);                      // normals in + out
  return b;
}

void skin_bench(benchmark::State& state, SkinningMethod method, bool normals) {
  const int threads = static_cast<int>(state.range(0));
  Mesh& m = mesh();
  const SkinningJob job = m.job(method, normals);
  std::string why;
  if (!job.validate(&why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  for (auto _ : state) {
    // One core: run() (the caller validated once, as the contract asks). All cores:
    // run_parallel, which validates the job (joint indices included) on every call.
    const bool ok = threads == 1 ? job.run() : run_parallel(job, threads);
    if (!ok) {
      state.SkipWithError("skinning failed");
      return;
    }
    benchmark::DoNotOptimize(m.out_pos.p);
    benchmark::ClobberMemory();
  }
  const double bpv = bytes_per_vertex(method, normals);
  const double n = double(kVertices) * state.iterations();
  state.SetItemsProcessed(static_cast<int64_t>(n));
  state.counters["ns_per_vertex"] =
      benchmark::Counter(n * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["GB_per_s"] = benchmark::Counter(n * bpv * 1e-9, benchmark::Counter::kIsRate);
  state.counters["bytes_per_vertex"] = bpv;
  // fraction_of_triad is GB_per_s / triad: a rate times a constant, so it is a rate counter too.
  const double tri = g_triad_gbs[std::min(threads, 2)];
  if (tri > 0)
    state.counters["fraction_of_triad"] = benchmark::Counter(n * bpv * 1e-9 / tri, benchmark::Counter::kIsRate);
}

// Triad and LBS (positions + normals) alternated within each iteration, so both see the same
// moment of the host: on a VM whose second vCPU is shared with other tenants the bandwidth
// drifts by 2x within a minute, and a triad measured before the run compares two different
// machines. Reports each one's best and median over the iterations and the fraction of the
// paired medians (median over iterations of skin_GB_per_s / triad_GB_per_s of the same iteration).
void BM_LBS4_PositionsNormals_PairedWithTriad(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  Mesh& m = mesh();
  const SkinningJob job = m.job(SkinningMethod::Linear, true);
  std::string why;
  if (!job.validate(&why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  Triad& t = triad();
  const double bpv = bytes_per_vertex(SkinningMethod::Linear, true);
  std::vector<double> skin_s, triad_s, ratio;
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = clock::now();
    t.run(threads);
    benchmark::DoNotOptimize(t.a.p);
    benchmark::ClobberMemory();
    const auto t1 = clock::now();
    const bool ok = threads == 1 ? job.run() : run_parallel(job, threads);
    benchmark::DoNotOptimize(m.out_pos.p);
    benchmark::ClobberMemory();
    const auto t2 = clock::now();
    if (!ok) {
      state.SkipWithError("skinning failed");
      return;
    }
    triad_s.push_back(std::chrono::duration<double>(t1 - t0).count());
    skin_s.push_back(std::chrono::duration<double>(t2 - t1).count());
    ratio.push_back((double(kVertices) * bpv / skin_s.back()) / (Triad::bytes() / triad_s.back()));
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const double best_skin = *std::min_element(skin_s.begin(), skin_s.end());
  const double best_triad = *std::min_element(triad_s.begin(), triad_s.end());
  state.counters["skin_ns_per_vertex_best"] = best_skin / double(kVertices) * 1e9;
  state.counters["skin_ns_per_vertex_median"] = median(skin_s) / double(kVertices) * 1e9;
  state.counters["triad_GB_per_s_best"] = Triad::bytes() / best_triad * 1e-9;
  state.counters["triad_GB_per_s_median"] = Triad::bytes() / median(triad_s) * 1e-9;
  state.counters["fraction_of_triad_paired_median"] = median(ratio);
  state.counters["fraction_of_triad_best_vs_best"] =
      (double(kVertices) * bpv / best_skin) / (Triad::bytes() / best_triad);
}
BENCHMARK(BM_LBS4_PositionsNormals_PairedWithTriad)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Iterations(40)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_LBS4_PositionsNormals(benchmark::State& s) { skin_bench(s, SkinningMethod::Linear, true); }
void BM_LBS4_Positions(benchmark::State& s) { skin_bench(s, SkinningMethod::Linear, false); }
void BM_Rigid_PositionsNormals(benchmark::State& s) { skin_bench(s, SkinningMethod::Rigid, true); }
void BM_Rigid_Positions(benchmark::State& s) { skin_bench(s, SkinningMethod::Rigid, false); }
// In cache: the first 4096 vertices only (288 KiB with normals: L2), one core, to see the
// kernel's compute time without the memory stream.
constexpr size_t kInCacheVertices = 4096;

void skin_bench_in_cache(benchmark::State& state, SkinningMethod method) {
  Mesh& m = mesh();
  SkinningJob job = m.job(method, true);
  const size_t n = kInCacheVertices;
  job.joints = job.joints.first(kInfluences * n);
  job.weights = job.weights.first(kInfluences * n);
  job.in_positions = job.in_positions.first(3 * n);
  job.in_normals = job.in_normals.first(3 * n);
  job.out_positions = job.out_positions.first(3 * n);
  job.out_normals = job.out_normals.first(3 * n);
  for (auto _ : state) {
    if (!job.run()) {
      state.SkipWithError("skinning failed");
      return;
    }
    benchmark::DoNotOptimize(m.out_pos.p);
    benchmark::ClobberMemory();
  }
  const double v = double(n) * state.iterations();
  state.SetItemsProcessed(static_cast<int64_t>(v));
  state.counters["ns_per_vertex"] =
      benchmark::Counter(v * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_LBS4_PositionsNormals_InCache(benchmark::State& s) { skin_bench_in_cache(s, SkinningMethod::Linear); }
void BM_Rigid_PositionsNormals_InCache(benchmark::State& s) { skin_bench_in_cache(s, SkinningMethod::Rigid); }
BENCHMARK(BM_LBS4_PositionsNormals_InCache)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Rigid_PositionsNormals_InCache)->UseRealTime()->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_LBS4_PositionsNormals)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LBS4_Positions)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rigid_PositionsNormals)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rigid_Positions)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Dual quaternion skinning of the same mesh: the rigid part (rotation, translation) of each
// palette matrix, so the job takes DQS's one-phase path (4 influences, ≤ 64 joints: the AVX-512
// kernel where the CPU has it).
struct DqsPalette {
  std::vector<DualQuat> dq;
  DqsPalette() {
    dq.resize(mesh().palette.size());
    std::string why;
    if (!dual_quaternion_palette(mesh().palette, dq, {}, nullptr, &why)) std::abort();
  }
};
DqsPalette& dqs_palette() {
  static DqsPalette p;
  return p;
}

DualQuatSkinningJob dqs_job() {
  Mesh& m = mesh();
  DualQuatSkinningJob j;
  j.palette = dqs_palette().dq;
  j.joints = m.joints.cspan();
  j.weights = m.weights.cspan();
  j.in_positions = m.pos.cspan();
  j.in_normals = m.nrm.cspan();
  j.out_positions = m.out_pos.span();
  j.out_normals = m.out_nrm.span();
  return j;
}

void BM_DQS4_PositionsNormals(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const DualQuatSkinningJob job = dqs_job();
  if (!job.validate()) {
    state.SkipWithError("invalid DQS job");
    return;
  }
  for (auto _ : state) {
    const bool ok = threads == 1 ? job.run() : run_parallel(job, threads);
    if (!ok) {
      state.SkipWithError("skinning failed");
      return;
    }
    benchmark::DoNotOptimize(mesh().out_pos.p);
    benchmark::ClobberMemory();
  }
  const double bpv = bytes_per_vertex(SkinningMethod::Linear, true);
  const double n = double(kVertices) * state.iterations();
  state.SetItemsProcessed(static_cast<int64_t>(n));
  state.counters["ns_per_vertex"] =
      benchmark::Counter(n * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["GB_per_s"] = benchmark::Counter(n * bpv * 1e-9, benchmark::Counter::kIsRate);
  const double tri = g_triad_gbs[std::min(threads, 2)];
  if (tri > 0)
    state.counters["fraction_of_triad"] = benchmark::Counter(n * bpv * 1e-9 / tri, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DQS4_PositionsNormals)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// Self-check: the library's kernels (dispatched clone) against a scalar double reference.

bool self_check() {
  Mesh& m = mesh();
  const size_t n = kVertices;
  std::vector<float> ref_p(3 * n), ref_n(3 * n);
  bool ok = true;
  for (SkinningMethod method : {SkinningMethod::Linear, SkinningMethod::Rigid}) {
    for (bool normals : {true, false}) {
      for (int threads : {1, 2}) {
        std::fill_n(m.out_pos.p, 3 * n, std::nanf(""));
        std::fill_n(m.out_nrm.p, 3 * n, std::nanf(""));
        const SkinningJob job = m.job(method, normals);
        // Odd sub-ranges too, so vector remainders and unaligned starts are exercised.
        bool run_ok;
        if (threads == 1) {
          run_ok = job.run(0, 7) && job.run(7, 1000003) && job.run(1000003, n);
        } else {
          run_ok = run_parallel(job, threads);
        }
        double dp = 0, dn = 0;
        for (size_t v = 0; v < n; ++v) {
          double M[12] = {0};
          const uint16_t* J = m.joints.p + kInfluences * v;
          const float* W = m.weights.p + kInfluences * v;
          if (method == SkinningMethod::Linear) {
            for (int k = 0; k < kInfluences; ++k)
              for (int i = 0; i < 12; ++i) M[i] += double(W[k]) * m.palette[J[k]].m[i];
          } else {
            int best = 0;
            for (int k = 1; k < kInfluences; ++k)
              if (W[k] > W[best]) best = k;
            for (int i = 0; i < 12; ++i) M[i] = m.palette[J[best]].m[i];
          }
          const float* p = m.pos.p + 3 * v;
          const float* q = m.nrm.p + 3 * v;
          for (int r = 0; r < 3; ++r) {
            const double rp = M[4 * r] * p[0] + M[4 * r + 1] * p[1] + M[4 * r + 2] * p[2] + M[4 * r + 3];
            const double d = std::abs(rp - m.out_pos.p[3 * v + r]);
            dp = std::isnan(d) ? 1e30 : std::max(dp, d);
            if (normals) {
              const double rn = M[4 * r] * q[0] + M[4 * r + 1] * q[1] + M[4 * r + 2] * q[2];
              const double e = std::abs(rn - m.out_nrm.p[3 * v + r]);
              dn = std::isnan(e) ? 1e30 : std::max(dn, e);
            }
          }
        }
        const bool good = run_ok && dp <= 1e-5 && dn <= 1e-5;
        std::fprintf(stderr, "self-check %-6s %-17s threads=%d: max |dp| = %.2e, max |dn| = %.2e  %s\n",
                     method == SkinningMethod::Linear ? "LBS4" : "rigid", normals ? "positions+normals" : "positions",
                     threads, dp, dn, good ? "ok" : "FAILED");
        ok = ok && good;
      }
    }
  }
  // DQS: the dispatched kernel against a double-precision evaluation of the same formula
  // (hemisphere alignment to the heaviest influence, normalised blend, rigid transform).
  for (int threads : {1, 2}) {
    std::fill_n(m.out_pos.p, 3 * n, std::nanf(""));
    std::fill_n(m.out_nrm.p, 3 * n, std::nanf(""));
    const DualQuatSkinningJob job = dqs_job();
    const bool run_ok =
        threads == 1 ? job.run(0, 7) && job.run(7, 1000003) && job.run(1000003, n) : run_parallel(job, threads);
    const std::vector<DualQuat>& pal = dqs_palette().dq;
    double dp = 0, dn = 0;
    for (size_t v = 0; v < n; ++v) {
      const uint16_t* J = m.joints.p + kInfluences * v;
      const float* W = m.weights.p + kInfluences * v;
      int best = 0;
      for (int k = 1; k < kInfluences; ++k)
        if (W[k] > W[best]) best = k;
      const float* h = pal[J[best]].real;
      double b[8] = {0};
      for (int k = 0; k < kInfluences; ++k) {
        const DualQuat& d = pal[J[k]];
        const float dot = d.real[0] * h[0] + d.real[1] * h[1] + d.real[2] * h[2] + d.real[3] * h[3];
        const double w = dot < 0 ? -double(W[k]) : double(W[k]);
        for (int i = 0; i < 4; ++i) b[i] += w * d.real[i], b[4 + i] += w * d.dual[i];
      }
      const double inv = 1 / std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
      const Eigen::Quaterniond r(b[3] * inv, b[0] * inv, b[1] * inv, b[2] * inv);
      const Eigen::Quaterniond d(b[7] * inv, b[4] * inv, b[5] * inv, b[6] * inv);
      const Eigen::Vector3d t = 2 * (d * r.conjugate()).vec();
      const Eigen::Vector3d p(m.pos.p[3 * v], m.pos.p[3 * v + 1], m.pos.p[3 * v + 2]);
      const Eigen::Vector3d q(m.nrm.p[3 * v], m.nrm.p[3 * v + 1], m.nrm.p[3 * v + 2]);
      const Eigen::Vector3d rp = r * p + t, rn = r * q;
      for (int c = 0; c < 3; ++c) {
        const double e = std::abs(rp[c] - m.out_pos.p[3 * v + c]), f = std::abs(rn[c] - m.out_nrm.p[3 * v + c]);
        dp = std::isnan(e) ? 1e30 : std::max(dp, e);
        dn = std::isnan(f) ? 1e30 : std::max(dn, f);
      }
    }
    const bool good = run_ok && dp <= 1e-5 && dn <= 1e-5;
    std::fprintf(stderr, "self-check DQS4   positions+normals threads=%d: max |dp| = %.2e, max |dn| = %.2e  %s\n",
                 threads, dp, dn, good ? "ok" : "FAILED");
    ok = ok && good;
  }
  return ok;
}

const char* dispatched_isa() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4 (AVX-512)";
  if (__builtin_cpu_supports("x86-64-v3")) return "x86-64-v3 (AVX2+FMA)";
  return "default (x86-64 baseline)";
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::fprintf(stderr, "CPU level the multiversioned kernels dispatch to: %s\n", dispatched_isa());
  if (!self_check()) {
    std::fprintf(stderr, "self-check failed: the skinning kernel disagrees with the scalar reference\n");
    return 2;
  }
  g_triad_gbs[1] = measure_triad(1);
  g_triad_gbs[2] = measure_triad(2);
  std::fprintf(stderr, "STREAM triad (best of 10): 1 thread %.1f GB/s, 2 threads %.1f GB/s\n", g_triad_gbs[1],
               g_triad_gbs[2]);
  benchmark::AddCustomContext("skinning_isa", dispatched_isa());
  benchmark::AddCustomContext("triad_GB_per_s_1thread", std::to_string(g_triad_gbs[1]));
  benchmark::AddCustomContext("triad_GB_per_s_2threads", std::to_string(g_triad_gbs[2]));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
