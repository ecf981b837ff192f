// Cage deformers and dual quaternion skinning.
//
//   BM_CageWeights/<method>     weights of a 100k-vertex mesh in a 972-triangle cage (a box,
//                               each side 9 × 9 squares: 488 vertices), all cores, one run
//   BM_CageDeform/<form>/<thr>  one frame: 100k vertices × 488 cage vertices (MVC), dense
//                               double, dense float, sparse float (τ = 1e-3); counter fps
//   BM_Skin/<method>/<thr>      LBS (SkinningJob, the run-time dispatched kernel) and DQS
//                               (DualQuatSkinningJob) on 1M vertices, 4 influences, 64 rigid
//                               joints, positions + normals; counter ns_per_vertex (Google
//                               Benchmark prints an inverted rate with an "s" suffix: read ns)
//
// The mesh is 100k points spread through the box (a real asset has ~3k vertices; the cost
// depends only on the counts). Before timing, DQS on rigid joints is checked against LBS where
// every influence of a vertex is the same joint (they must agree to 1e-5).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <random>
#include <thread>
#include <vector>

#include "animkit/deform/cage_deformer.h"
#include "animkit/deform/dual_quaternion_skinning.h"
#include "animkit/deform/mesh_data.h"
#include "animkit/deform/skinning.h"

namespace {

using namespace animkit;

constexpr Eigen::Index kMeshVertices = 100000;

struct CageRig {
  CagePoints V, P;
  CageFaces F;
  CageRig() {
    box_cage(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), 9, V, F);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.95, 0.95);
    P.resize(kMeshVertices, 3);
    for (Eigen::Index i = 0; i < P.rows(); ++i) P.row(i) << u(rng), u(rng), u(rng);
  }
};

CageRig& rig() {
  static CageRig r;
  return r;
}

void BM_CageWeights(benchmark::State& state, CageMethod method) {
  const CageRig& r = rig();
  for (auto _ : state) {
    CageWeights w = compute_cage_weights(r.V, r.F, r.P, method, 0);
    benchmark::DoNotOptimize(w.dense.data());
  }
  state.counters["points"] = static_cast<double>(r.P.rows());
  state.counters["cage_triangles"] = static_cast<double>(r.F.rows());
  state.counters["threads"] = std::thread::hardware_concurrency();
}
BENCHMARK_CAPTURE(BM_CageWeights, mvc, CageMethod::MeanValue)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_CageWeights, green, CageMethod::Green)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

struct Frames {
  CageWeights dense;
  CageWeightsF dense_f, sparse_f;
  CagePoints controls;
  Points controls_f;
  double sparse_fraction = 0;
  Frames() {
    const CageRig& r = rig();
    dense = compute_cage_weights(r.V, r.F, r.P, CageMethod::MeanValue, 0);
    dense_f = to_float(dense);
    CageWeights s = dense;
    sparsify_cage_weights(s, 1e-3);
    sparse_fraction = double(s.stored()) / double(dense.stored());
    sparse_f = to_float(s);
    CagePoints bent = r.V;
    for (Eigen::Index i = 0; i < bent.rows(); ++i) bent(i, 0) += 0.3 * bent(i, 1) * bent(i, 1);
    cage_controls(CageMethod::MeanValue, r.V, bent, r.F, controls);
    controls_f = controls.cast<float>();
  }
};

Frames& frames() {
  static Frames f;
  return f;
}

template <class W, class C, class O>
void deform_bench(benchmark::State& state, const W& w, const C& controls, O& out) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    deform_with_cage(w, controls, out, threads);
    benchmark::ClobberMemory();
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["stored_weights"] = static_cast<double>(w.stored());
}

void BM_CageDeform_DenseDouble(benchmark::State& s) {
  CagePoints out;
  deform_bench(s, frames().dense, frames().controls, out);
}
void BM_CageDeform_DenseFloat(benchmark::State& s) {
  Points out;
  deform_bench(s, frames().dense_f, frames().controls_f, out);
}
void BM_CageDeform_SparseFloat(benchmark::State& s) {
  Points out;
  deform_bench(s, frames().sparse_f, frames().controls_f, out);
  s.counters["kept_fraction"] = frames().sparse_fraction;
}
BENCHMARK(BM_CageDeform_DenseDouble)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CageDeform_DenseFloat)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CageDeform_SparseFloat)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// Skinning: LBS vs DQS.

constexpr size_t kSkinVertices = size_t(1) << 20;

struct SkinData {
  std::vector<SkinMatrix> palette;
  std::vector<DualQuat> dq;
  std::vector<uint16_t> J;
  std::vector<float> W, P, N, PO, NO;
  SkinData() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<float> u(-1, 1), pos(0, 1);
    for (int j = 0; j < 64; ++j) {
      Quat q(u(rng), u(rng), u(rng), u(rng));
      q.normalize();
      palette.push_back(SkinMatrix::from(trs_matrix(Vec3(u(rng), u(rng), u(rng)), q, Vec3::Ones())));
    }
    dq.resize(64);
    std::string why;
    if (!dual_quaternion_palette(palette, dq, {}, nullptr, &why)) std::abort();
    std::uniform_int_distribution<int> joint(0, 63);
    for (size_t v = 0; v < kSkinVertices; ++v) {
      float w[4], sum = 0;
      for (int k = 0; k < 4; ++k) sum += w[k] = pos(rng) + 1e-3f;
      for (int k = 0; k < 4; ++k) J.push_back(static_cast<uint16_t>(joint(rng))), W.push_back(w[k] / sum);
      Vec3 n(u(rng), u(rng), u(rng));
      n.normalize();
      for (int c = 0; c < 3; ++c) P.push_back(u(rng)), N.push_back(n[c]);
    }
    PO.resize(P.size());
    NO.resize(N.size());
  }
  template <class Job>
  void fill(Job& j) {
    j.joints = J;
    j.weights = W;
    j.in_positions = P;
    j.in_normals = N;
    j.out_positions = PO;
    j.out_normals = NO;
  }
};

SkinData& skin() {
  static SkinData d;
  return d;
}

void BM_Skin_LBS(benchmark::State& state) {
  SkinData& d = skin();
  SkinningJob job;
  job.palette = d.palette;
  d.fill(job);
  for (auto _ : state) run_parallel(job, static_cast<int>(state.range(0)));
  state.counters["ns_per_vertex"] = benchmark::Counter(static_cast<double>(state.iterations() * kSkinVertices) / 1e9,
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_Skin_DQS(benchmark::State& state) {
  SkinData& d = skin();
  DualQuatSkinningJob job;
  job.palette = d.dq;
  d.fill(job);
  for (auto _ : state) run_parallel(job, static_cast<int>(state.range(0)));
  state.counters["ns_per_vertex"] = benchmark::Counter(static_cast<double>(state.iterations() * kSkinVertices) / 1e9,
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Skin_LBS)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Skin_DQS)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// DQS on single-joint vertices must match the joint's matrix (LBS) — a correctness gate.
bool check_dqs() {
  SkinData& d = skin();
  const size_t n = 4096;
  std::vector<float> W1(4 * n), lp(3 * n), dp(3 * n);
  std::vector<uint16_t> J1(4 * n);
  for (size_t v = 0; v < n; ++v) {
    J1[4 * v] = J1[4 * v + 1] = J1[4 * v + 2] = J1[4 * v + 3] = d.J[4 * v];
    for (int k = 0; k < 4; ++k) W1[4 * v + k] = d.W[4 * v + k];
  }
  SkinningJob l;
  l.palette = d.palette;
  l.joints = J1;
  l.weights = W1;
  l.in_positions = {d.P.data(), 3 * n};
  l.out_positions = lp;
  DualQuatSkinningJob q;
  q.palette = d.dq;
  q.joints = J1;
  q.weights = W1;
  q.in_positions = {d.P.data(), 3 * n};
  q.out_positions = dp;
  if (!l.run() || !q.run()) return false;
  for (size_t i = 0; i < lp.size(); ++i)
    if (std::abs(lp[i] - dp[i]) > 1e-5f) return false;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (!check_dqs()) {
    std::fprintf(stderr, "deform_bench: DQS disagrees with LBS on single-joint vertices\n");
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
