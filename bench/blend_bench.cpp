// BlendingJob: 64 joints, 2/4/8 layers of distinct random poses, weights summing to 1 (the
// rest pose not needed), per mode; and with one additive layer on top. Reported as ns per joint
// per layer, the measure of ozz-animation's BlendingJob beside it in docs/PERFORMANCE.md.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "animkit/blend/blending_job.h"
#include "animkit/blend/soa_blending_job.h"

namespace {
using namespace animkit;
using namespace animkit::blend;

std::vector<Transform> random_pose(std::mt19937& g, int n) {
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Transform> p(n);
  for (Transform& t : p) {
    t.translation = Vec3(u(g), u(g), u(g));
    t.rotation = Quat(u(g), u(g), u(g), u(g)).normalized();
    t.scale = Vec3(1 + 0.3f * u(g), 1 + 0.3f * u(g), 1 + 0.3f * u(g));
  }
  return p;
}

void run(benchmark::State& state, RotationBlend mode, bool additive) {
  const int layers = static_cast<int>(state.range(0)), joints = 64;
  std::mt19937 g(1);
  std::vector<std::vector<Transform>> poses;
  for (int i = 0; i < layers + 1; ++i) poses.push_back(random_pose(g, joints));
  const std::vector<Transform> rest = random_pose(g, joints);
  std::vector<Transform> out(joints);
  std::vector<BlendingLayer> ls, add;
  for (int i = 0; i < layers; ++i) ls.push_back({poses[i], 1.0f / layers, {}});
  if (additive) add.push_back({poses[layers], 0.5f, {}});
  BlendingContext ctx;
  BlendingJob job;
  job.layers = ls;
  job.additive_layers = add;
  job.rest = rest;
  job.rotation = mode;
  job.context = &ctx;
  job.output = out;
  for (auto _ : state) {
    if (!job.run()) state.SkipWithError("run failed");
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_joint_layer"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * joints * (layers + (additive ? 1 : 0)),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_BlendNlerp(benchmark::State& s) { run(s, RotationBlend::Nlerp, false); }
void BM_BlendSlerp(benchmark::State& s) { run(s, RotationBlend::Slerp, false); }
void BM_BlendNlerpPlusAdditive(benchmark::State& s) { run(s, RotationBlend::Nlerp, true); }
// The same blend on SoA poses (SoaBlendingJob), and the cost of bringing one sampled Transform
// array into SoA (to_soa), per joint.
void BM_SoaBlendNlerp(benchmark::State& state) {
  const int layers = static_cast<int>(state.range(0)), joints = 64;
  std::mt19937 g(1);
  std::vector<SoaPose> poses(layers);
  for (SoaPose& p : poses) to_soa(random_pose(g, joints), p);
  SoaPose rest, out(joints);
  to_soa(random_pose(g, joints), rest);
  std::vector<SoaBlendingLayer> ls;
  for (int i = 0; i < layers; ++i) ls.push_back({&poses[i], 1.0f / layers, {}});
  BlendingContext ctx;
  SoaBlendingJob job;
  job.layers = ls;
  job.rest = &rest;
  job.context = &ctx;
  job.output = &out;
  for (auto _ : state) {
    if (!job.run()) state.SkipWithError("run failed");
    benchmark::DoNotOptimize(out[SoaPose::Qw]);
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_joint_layer"] = benchmark::Counter(static_cast<double>(state.iterations()) * joints * layers,
                                                            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SoaBlendNlerp)->ArgName("layers")->Arg(2)->Arg(4)->Arg(8);

void BM_ToSoa(benchmark::State& state) {
  std::mt19937 g(1);
  const std::vector<Transform> pose = random_pose(g, 64);
  SoaPose out(64);
  for (auto _ : state) {
    to_soa(pose, out);
    benchmark::DoNotOptimize(out[SoaPose::Qw]);
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_joint"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 64, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ToSoa);

BENCHMARK(BM_BlendNlerp)->ArgName("layers")->Arg(2)->Arg(4)->Arg(8);
BENCHMARK(BM_BlendSlerp)->ArgName("layers")->Arg(2)->Arg(4)->Arg(8);
BENCHMARK(BM_BlendNlerpPlusAdditive)->ArgName("layers")->Arg(2)->Arg(4)->Arg(8);

}  // namespace

BENCHMARK_MAIN();
