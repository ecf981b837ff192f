// Retargeting a whole take: CMU 01_01 (2 752 frames at 120 Hz, 31 joints) onto the Mixamo
// skeleton of test_freebvh.bvh (65 joints, 22 mapped), the way `animkit retarget` runs it
// (map made beforehand; the transfer, and with ik_feet the contact detection and leg IK).
#include <benchmark/benchmark.h>

#include "animkit/io/load.h"
#include "animkit/retarget/retarget.h"

namespace {
using namespace animkit;

void BM_RetargetTake(benchmark::State& state) {
  const std::string data = std::string(ANIMKIT_BENCH_SHARED_DIR) + "/data/bvh/";
  const Scene source = load_scene(data + "cmu/01_01.bvh");
  const Scene target = load_scene(data + "bvh-python/test_freebvh.bvh");
  const retarget::BoneMap map = retarget::make_bone_map("auto", source.skeleton, "cmu", target.skeleton, "mixamo");
  retarget::RetargetOptions o;
  o.ik_feet = state.range(0) != 0;
  size_t frames = 0;
  for (auto _ : state) {
    const retarget::RetargetResult r = retarget::retarget_clip(source, source.clips[0], target, map, o);
    frames = r.times.size();
    benchmark::DoNotOptimize(r.clip.tracks.data());
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * frames, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RetargetTake)->ArgName("ik_feet")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
