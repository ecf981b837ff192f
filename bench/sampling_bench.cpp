// Clip sampling and forward kinematics: a 64-joint, 5 s clip with keys at 30 Hz (LINEAR
// translations, LINEAR quaternion rotations, random smooth motion), played forward at 60 Hz
// with a SamplingCursor (looping). Reports ns per joint (counter `ns_per_joint`) for
// sample_clip alone (into Transforms and into a SoaPose), for local_matrices + local_to_model (and each of the two alone), and for
// both together. The cursor is prepared (SoA copy of the keys) before the timed loop.
//
// Before timing, one full playback loop is checked against an exact reference (double
// precision: linear interpolation, and slerp by acos/sin) and the binary exits non-zero if a
// rotation or translation is off by more than 1e-5.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "animkit/blend/blending_job.h"
#include "animkit/blend/soa_blending_job.h"
#include "animkit/clips/clip.h"
#include "animkit/io/load.h"
#include "animkit/scene/pose.h"
#include "animkit/skeleton/skeleton.h"

namespace {

using namespace animkit;

constexpr int kJoints = 64;
constexpr float kDuration = 5.0f;
constexpr float kKeyRate = 30.0f;
constexpr float kPlayRate = 60.0f;

struct Data {
  Clip clip;
  Skeleton skeleton;
};

const Data& data() {
  static const Data d = [] {
    Data d;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1, 1), ph(0, 6.2831853f), fr(0.2f, 1.5f);
    const int keys = static_cast<int>(kDuration * kKeyRate) + 1;  // 151
    for (int j = 0; j < kJoints; ++j) {
      // Hierarchy: every joint hangs below one of the three before it (root: joint 0).
      const int parent = j == 0 ? -1 : std::max(0, j - 1 - static_cast<int>(rng() % 3));
      Transform rest;
      rest.translation = Vec3(u(rng), u(rng), u(rng)) * 0.2f;
      std::string name = "j";
      name += std::to_string(j);
      d.skeleton.add_joint(name, parent, rest);

      Track tt, tr;
      tt.target = tr.target = j;
      tt.path = TrackPath::Translation;
      tr.path = TrackPath::Rotation;
      tt.interpolation = tr.interpolation = Interpolation::Linear;
      tt.width = 3;
      tr.width = 4;
      // Smooth motion: a sum of two sinusoids per channel; rotations as an axis-angle vector
      // (up to ~1.2 rad) turned into a quaternion, so neighbouring keys are a few degrees apart.
      float f[6], p[6], a[6];
      for (int c = 0; c < 6; ++c) {
        f[c] = fr(rng);
        p[c] = ph(rng);
        a[c] = u(rng);
      }
      Quat prev = Quat::Identity();
      for (int k = 0; k < keys; ++k) {
        const float t = k / kKeyRate;
        tt.times.push_back(t);
        tr.times.push_back(t);
        for (int c = 0; c < 3; ++c)
          tt.values.push_back(rest.translation[c] + 0.05f * a[c] * std::sin(6.2831853f * f[c] * t + p[c]));
        Eigen::Vector3f r;
        for (int c = 0; c < 3; ++c)
          r[c] = 0.7f * a[3 + c] * std::sin(6.2831853f * f[3 + c] * t + p[3 + c]) +
                 0.3f * std::sin(6.2831853f * 2.3f * f[c] * t + p[c]);
        const float angle = r.norm();
        Quat q = angle > 0 ? Quat(Eigen::AngleAxisf(angle, r / angle)) : Quat::Identity();
        if (k > 0 && q.coeffs().dot(prev.coeffs()) < 0) q.coeffs() = -q.coeffs();  // as exporters do
        prev = q;
        tr.values.insert(tr.values.end(), {q.x(), q.y(), q.z(), q.w()});
      }
      d.clip.tracks.push_back(std::move(tt));
      d.clip.tracks.push_back(std::move(tr));
    }
    d.clip.name = "random_smooth";
    for (const Track& t : d.clip.tracks) t.validate("bench", "track");
    d.skeleton.validate();
    return d;
  }();
  return d;
}

void BM_SampleClip(benchmark::State& state) {
  const Data& d = data();
  SamplingCursor cursor;
  cursor.reset(d.clip);
  std::vector<Transform> locals(d.skeleton.rest);
  std::vector<std::vector<float>> weights;
  const float dt = 1.0f / kPlayRate;
  float t = 0;
  for (auto _ : state) {
    sample_clip(d.clip, t, Extrapolation::Loop, cursor, locals, weights);
    benchmark::DoNotOptimize(locals.data());
    benchmark::ClobberMemory();
    t += dt;
    if (t > kDuration) t -= kDuration;  // keep float time precise; Loop wraps the cursor back
  }
  const double joints = double(kJoints) * state.iterations();
  state.SetItemsProcessed(static_cast<int64_t>(joints));
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleClip);

// The same playback into a structure-of-arrays pose (what SoaBlendingJob reads).
void BM_SampleClipSoa(benchmark::State& state) {
  const Data& d = data();
  SamplingCursor cursor;
  cursor.reset(d.clip);
  SoaPose locals;
  to_soa(d.skeleton.rest, locals);
  std::vector<std::vector<float>> weights;
  const float dt = 1.0f / kPlayRate;
  float t = 0;
  for (auto _ : state) {
    sample_clip(d.clip, t, Extrapolation::Loop, cursor, locals, weights);
    benchmark::DoNotOptimize(locals[SoaPose::Qw]);
    benchmark::ClobberMemory();
    t += dt;
    if (t > kDuration) t -= kDuration;
  }
  const double joints = double(kJoints) * state.iterations();
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleClipSoa);

// What a runtime (and LayerBlend) does each frame: four layers sampled from the clip at
// different phases, then blended (nlerp, weights 1/4): into SoA poses and SoaBlendingJob, or into
// Transform arrays and BlendingJob. ns per joint per layer, sampling included.
template <bool Soa>
void sample_and_blend(benchmark::State& state) {
  const Data& d = data();
  constexpr int kLayers = 4;
  std::vector<SamplingCursor> cursors(kLayers);
  std::vector<std::vector<float>> weights;
  std::vector<SoaPose> soa(kLayers);
  SoaPose soa_rest, soa_out(kJoints);
  to_soa(d.skeleton.rest, soa_rest);
  std::vector<std::vector<Transform>> aos(kLayers, d.skeleton.rest);
  std::vector<Transform> out(kJoints);
  std::vector<blend::SoaBlendingLayer> soa_layers;
  std::vector<blend::BlendingLayer> aos_layers;
  for (int i = 0; i < kLayers; ++i) {
    to_soa(d.skeleton.rest, soa[i]);
    soa_layers.push_back({&soa[i], 1.0f / kLayers, {}});
    aos_layers.push_back({aos[i], 1.0f / kLayers, {}});
  }
  blend::BlendingContext ctx;
  blend::SoaBlendingJob soa_job;
  soa_job.layers = soa_layers;
  soa_job.rest = &soa_rest;
  soa_job.context = &ctx;
  soa_job.output = &soa_out;
  blend::BlendingJob aos_job;
  aos_job.layers = aos_layers;
  aos_job.rest = d.skeleton.rest;
  aos_job.context = &ctx;
  aos_job.output = out;
  const float dt = 1.0f / kPlayRate;
  float t = 0;
  for (auto _ : state) {
    for (int i = 0; i < kLayers; ++i) {
      const float ti = t + 1.2f * i;
      if constexpr (Soa)
        sample_clip(d.clip, ti, Extrapolation::Loop, cursors[i], soa[i], weights);
      else
        sample_clip(d.clip, ti, Extrapolation::Loop, cursors[i], aos[i], weights);
    }
    if (!(Soa ? soa_job.run() : aos_job.run())) state.SkipWithError("blend failed");
    benchmark::DoNotOptimize(soa_out[SoaPose::Qw]);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    t += dt;
    if (t > kDuration) t -= kDuration;
  }
  state.counters["ns_per_joint_layer"] = benchmark::Counter(double(kJoints) * kLayers * state.iterations() * 1e-9,
                                                            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_SampleAndBlend4Soa(benchmark::State& s) { sample_and_blend<true>(s); }
void BM_SampleAndBlend4Aos(benchmark::State& s) { sample_and_blend<false>(s); }
BENCHMARK(BM_SampleAndBlend4Soa);
BENCHMARK(BM_SampleAndBlend4Aos);

// Local-to-model for the poses the clip produces (a 300-frame loop of sampled poses, so the
// matrices are realistic and not one constant input).
void BM_LocalToModel(benchmark::State& state) {
  const Data& d = data();
  const int frames = static_cast<int>(kDuration * kPlayRate);
  std::vector<std::vector<Transform>> poses(frames, d.skeleton.rest);
  {
    SamplingCursor cursor;
    cursor.reset(d.clip);
    std::vector<std::vector<float>> weights;
    for (int f = 0; f < frames; ++f) sample_clip(d.clip, f / kPlayRate, Extrapolation::Loop, cursor, poses[f], weights);
  }
  std::vector<Mat4> locals(kJoints), models(kJoints);
  int f = 0;
  for (auto _ : state) {
    local_matrices(poses[f], locals);
    local_to_model(d.skeleton.parents, locals, models);
    benchmark::DoNotOptimize(models.data());
    benchmark::ClobberMemory();
    if (++f == frames) f = 0;
  }
  const double joints = double(kJoints) * state.iterations();
  state.SetItemsProcessed(static_cast<int64_t>(joints));
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LocalToModel);

// The two FK passes alone (same poses): TRS → matrices, and the parent → child products.
void BM_LocalMatricesOnly(benchmark::State& state) {
  const Data& d = data();
  const int frames = static_cast<int>(kDuration * kPlayRate);
  std::vector<std::vector<Transform>> poses(frames, d.skeleton.rest);
  {
    SamplingCursor cursor;
    std::vector<std::vector<float>> weights;
    for (int f = 0; f < frames; ++f) sample_clip(d.clip, f / kPlayRate, Extrapolation::Loop, cursor, poses[f], weights);
  }
  std::vector<Mat4> locals(kJoints);
  int f = 0;
  for (auto _ : state) {
    local_matrices(poses[f], locals);
    benchmark::DoNotOptimize(locals.data());
    benchmark::ClobberMemory();
    if (++f == frames) f = 0;
  }
  const double joints = double(kJoints) * state.iterations();
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LocalMatricesOnly);

void BM_LocalToModelOnly(benchmark::State& state) {
  const Data& d = data();
  const int frames = static_cast<int>(kDuration * kPlayRate);
  std::vector<std::vector<Mat4>> locals(frames, std::vector<Mat4>(kJoints));
  {
    SamplingCursor cursor;
    std::vector<Transform> pose(d.skeleton.rest);
    std::vector<std::vector<float>> weights;
    for (int f = 0; f < frames; ++f) {
      sample_clip(d.clip, f / kPlayRate, Extrapolation::Loop, cursor, pose, weights);
      local_matrices(pose, locals[f]);
    }
  }
  std::vector<Mat4> models(kJoints);
  int f = 0;
  for (auto _ : state) {
    local_to_model(d.skeleton.parents, locals[f], models);
    benchmark::DoNotOptimize(models.data());
    benchmark::ClobberMemory();
    if (++f == frames) f = 0;
  }
  const double joints = double(kJoints) * state.iterations();
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_LocalToModelOnly);

// Sampling and local-to-model together: one animated character's pose per frame.
void BM_SampleAndLocalToModel(benchmark::State& state) {
  const Data& d = data();
  SamplingCursor cursor;
  cursor.reset(d.clip);
  std::vector<Transform> pose(d.skeleton.rest);
  std::vector<std::vector<float>> weights;
  std::vector<Mat4> locals(kJoints), models(kJoints);
  const float dt = 1.0f / kPlayRate;
  float t = 0;
  for (auto _ : state) {
    sample_clip(d.clip, t, Extrapolation::Loop, cursor, pose, weights);
    local_matrices(pose, locals);
    local_to_model(d.skeleton.parents, locals, models);
    benchmark::DoNotOptimize(models.data());
    benchmark::ClobberMemory();
    t += dt;
    if (t > kDuration) t -= kDuration;
  }
  const double joints = double(kJoints) * state.iterations();
  state.SetItemsProcessed(static_cast<int64_t>(joints));
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_SampleAndLocalToModel);

// A real take, the Python module's benchmark (bench/python/bench_sample.py) in C++: CMU 01_01
// (2752 BVH frames, 31 joints) sampled at every frame and posed to world matrices by
// pose_scene without meshes, the path Scene.sample takes. ns per joint and frame.
void BM_PoseSceneCmu0101(benchmark::State& state) {
  static const Scene scene = load_scene(ANIMKIT_BENCH_SHARED_DIR "/data/bvh/cmu/01_01.bvh");
  const Clip& clip = scene.clips[0];
  const int frames = static_cast<int>(std::lround(clip.duration() / clip.sample_period)) + 1;
  PoseOptions opt;
  opt.meshes = false;
  PoseWorkspace ws;
  PosedScene posed;
  std::vector<Mat4> out(static_cast<size_t>(frames) * scene.skeleton.size());
  for (auto _ : state) {
    for (int f = 0; f < frames; ++f) {
      pose_scene(scene, &clip, static_cast<float>(f * clip.sample_period), opt, ws, posed);
      std::copy(ws.joint_world.begin(), ws.joint_world.end(), out.begin() + size_t(f) * scene.skeleton.size());
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double joints = double(frames) * scene.skeleton.size() * state.iterations();
  state.counters["ns_per_joint"] =
      benchmark::Counter(joints * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PoseSceneCmu0101)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------------------------
// Self-check against an exact double-precision reference over one playback loop (and a
// backward seek, and the clip's ends).

bool self_check() {
  const Data& d = data();
  SamplingCursor cursor;
  cursor.reset(d.clip);
  std::vector<Transform> pose(d.skeleton.rest);
  std::vector<std::vector<float>> weights;
  std::vector<float> times;
  for (int f = 0; f <= static_cast<int>(kDuration * kPlayRate) + 10; ++f) times.push_back(f / kPlayRate);
  times.insert(times.end(), {2.5f, 0.01f, 4.99f, 0.0f, kDuration, 1.234567f, 3.3333f});
  double max_dq = 0, max_dt = 0;
  for (float time : times) {
    sample_clip(d.clip, time, Extrapolation::Loop, cursor, pose, weights);
    const double u = clip_local_time(d.clip, time, Extrapolation::Loop);
    for (const Track& tr : d.clip.tracks) {
      const int n = tr.key_count();
      int k = 0;
      while (k + 2 < n && tr.times[k + 1] <= u) ++k;
      double s = (u - tr.times[k]) / (double(tr.times[k + 1]) - tr.times[k]);
      s = std::clamp(s, 0.0, 1.0);
      const float* a = &tr.values[k * tr.width];
      const float* b = a + tr.width;
      if (tr.path == TrackPath::Translation) {
        for (int c = 0; c < 3; ++c)
          max_dt = std::max(max_dt, std::abs(a[c] + s * (double(b[c]) - a[c]) - pose[tr.target].translation[c]));
      } else {
        Eigen::Quaterniond q0(a[3], a[0], a[1], a[2]), q1(b[3], b[0], b[1], b[2]);
        q0.normalize();
        q1.normalize();
        const Eigen::Quaterniond q = q0.slerp(s, q1);  // Eigen's slerp takes the shorter arc
        const Eigen::Quaterniond got = pose[tr.target].rotation.cast<double>();
        const double e = std::min((q.coeffs() - got.coeffs()).cwiseAbs().maxCoeff(),
                                  (q.coeffs() + got.coeffs()).cwiseAbs().maxCoeff());
        max_dq = std::max(max_dq, e);
      }
    }
  }
  const bool ok = max_dq <= 1e-5 && max_dt <= 1e-5;
  std::fprintf(stderr, "self-check: max |dq| = %.2e, max |dt| = %.2e vs exact slerp/lerp  %s\n", max_dq, max_dt,
               ok ? "ok" : "FAILED");
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!self_check()) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
