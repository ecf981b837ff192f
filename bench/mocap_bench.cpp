// Per-frame motion-capture solve: the CMU 31-joint skeleton (01_01.bvh) with markers on its
// bones (synthetic, known offsets, 5 mm noise), solved frame by frame with warm starts.
#include <benchmark/benchmark.h>

#include "animkit/io/bvh.h"
#include "animkit/io/osim.h"
#include "animkit/io/trc.h"
#include "animkit/mocap/batch_smoother.h"
#include "animkit/mocap/coordinate_take.h"
#include "animkit/mocap/synthetic.h"
#include "animkit/mocap/tracker.h"

namespace {

using namespace animkit;
using namespace animkit::mocap;

// The whole of 01_01 as a synthetic take: markers on bones at least `min_bone` of the longest.
struct SyntheticTake {
  Scene scene;
  MarkerSet set;
  MarkerTrajectories markers;
  std::vector<int> columns;
  explicit SyntheticTake(double min_bone) {
    scene = bvh_to_scene(load_bvh(std::string(ANIMKIT_BENCH_SHARED_DIR) + "/data/bvh/cmu/01_01.bvh"), "01_01");
    set = make_bone_marker_set(scene.skeleton, min_bone);
    SyntheticOptions so;
    so.noise_sigma = 0.005 / 0.0564444;  // 5 mm in CMU units
    markers = synthesize_markers(scene.skeleton, scene.clips[0], set, 120, so);
    for (size_t i = 0; i < set.markers.size(); ++i) columns.push_back(static_cast<int>(i));
  }
  Tracker tracker() const {
    TrackerOptions to;
    to.robust_scale = 0.02 / 0.0564444;
    return Tracker(scene.skeleton, set, columns, to);
  }
};

void BM_TrackFrame(benchmark::State& state) {
  const SyntheticTake take(static_cast<double>(state.range(0)) / 100.0);
  const MarkerSet& set = take.set;
  const MarkerTrajectories& m = take.markers;
  Tracker tracker = take.tracker();
  Eigen::VectorXd q;
  tracker.solve_frame(m, 0, q, true);
  int f = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.solve_frame(m, f, q, false));
    if (++f >= m.frame_count()) f = 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["markers"] = static_cast<double>(set.markers.size());
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// min bone fraction 25% → 48 markers, 40% → fewer markers on the long bones only.
BENCHMARK(BM_TrackFrame)->Arg(25)->Arg(40)->Unit(benchmark::kMicrosecond);

// The whole take (2752 frames, 48 markers) through track_take, in consecutive chunks over
// `threads` threads (each chunk warm from a 60-frame cold lead-in).
void BM_TrackTake(benchmark::State& state) {
  const SyntheticTake take(0.25);
  const MarkerTrajectories& m = take.markers;
  Tracker tracker = take.tracker();
  TakeOptions options;
  options.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(track_take(tracker, m, {}, options).frames.size());
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * m.frame_count(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrackTake)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// The batch solve (smooth_take) after the per-frame one, on the first 1200 frames (10 s) of
// the same take: frames per second of the smoothing alone, on `threads` chains of windows.
void BM_SmoothTake(benchmark::State& state) {
  SyntheticTake take(0.25);
  MarkerTrajectories& m = take.markers;
  m.positions.conservativeResize(1200, Eigen::NoChange);
  m.valid.conservativeResize(1200, Eigen::NoChange);
  Tracker tracker = take.tracker();
  const TakeResult tracked = track_take(tracker, m);
  SmootherOptions so = SmootherOptions::for_units(0.0564444);
  so.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    TakeResult r = tracked;
    state.ResumeTiming();
    smooth_take(tracker, m, r, so);
    benchmark::DoNotOptimize(r.configurations.data());
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * m.frame_count(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SmoothTake)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace

// OpenSim's IK problem in the model's own coordinates (animkit solve --coordinates): the Hamner
// running take (600 frames, 38 weighed markers) on subject02_registered.osim (37 coordinates,
// 29 free) with Tasks_IK.xml's weights, the whole take through solve_coordinates_take
// (model binding and report included), over `threads` consecutive chunks.
void BM_CoordinateTake(benchmark::State& state) {
  const std::string dir = std::string(ANIMKIT_BENCH_SHARED_DIR) + "/data/markers/opensim/hamner_running/";
  CoordinateTakeInput in;
  in.model = load_osim(dir + "subject02_registered.osim");
  in.model_file = "subject02_registered.osim";
  in.markers = load_trc(dir + "subject02_running.trc");
  in.markers_file = "subject02_running.trc";
  in.marker_weights = load_osim_marker_weights(dir + "Tasks_IK.xml");
  CoordinateTakeOptions o;
  o.marker_up = 'y';
  o.threads = static_cast<int>(state.range(0));
  double rms = 0;
  for (auto _ : state) rms = solve_coordinates_take(in, o).report.mean_rms_error_m;
  state.counters["frames_per_second"] = benchmark::Counter(static_cast<double>(state.iterations()) * in.markers.frame_count(),
                                                           benchmark::Counter::kIsRate);
  state.counters["marker_rms_mm"] = 1e3 * rms;
}
BENCHMARK(BM_CoordinateTake)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
