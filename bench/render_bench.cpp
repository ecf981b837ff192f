// Rendering speed: frames per second of a 640×480 render of the procedural character refined
// to about 10k triangles (21 joints, skinned, walking), with and without the skeleton
// overlay, and the posing included or not. Also the cost of the PNG encode. Counters:
//   fps          frames per second (items_per_second)
//   triangles    triangles drawn per frame
// BM_Render640x480NoGround leaves the floor out, to show what the floor shading costs.
// OSMesa runs on llvmpipe with LP_NUM_THREADS threads (default: all cores).
#include <benchmark/benchmark.h>

#include "animkit/io/load.h"
#include "animkit/render/camera.h"
#include "animkit/render/image.h"
#include "animkit/render/renderer.h"
#include "animkit/render/scene_frame.h"
#include "animkit/scene/procedural_character.h"

namespace {

using namespace animkit;
using namespace animkit::render;

struct Setup {
  Scene scene;
  RenderSettings settings;
  const Clip* clip;
  size_t triangles = 0;
  Setup(int w, int h) {
    CharacterOptions o;
    o.ring_segments = 20;  // 6.2k → ~10k triangles
    o.ring_spacing = 0.02f;
    scene = make_procedural_character(o);
    clip = &scene.clips[0];
    for (const Mesh& m : scene.meshes)
      for (const Primitive& p : m.primitives) triangles += p.triangle_count();
    const std::vector<float> times = frame_times(0, clip->duration(), 30);
    const Bounds3 box = animation_bounds(scene, clip, times, {}, {});
    settings.width = w, settings.height = h;
    settings.camera = frame_bounds(box, float(w) / float(h));
    settings.ground = ground_for_bounds(box);
  }
};

void run(benchmark::State& state, bool skeleton, bool pose_each_frame, bool ground = true) {
  static Setup setup(640, 480);
  setup.settings.draw_ground = ground;
  Renderer renderer;
  PoseWorkspace ws;
  PosedScene posed;
  SceneDrawOptions draw;
  draw.skeleton = skeleton;
  pose_scene(setup.scene, setup.clip, 0.3f, {}, ws, posed);
  // Warm up: the first frames compile llvmpipe's shaders and allocate the framebuffers.
  for (int i = 0; i < 3; ++i)
    benchmark::DoNotOptimize(renderer.render(scene_frame(setup.scene, posed, draw), setup.settings).rgb.data());
  int frame = 0;
  for (auto _ : state) {
    if (pose_each_frame) pose_scene(setup.scene, setup.clip, (frame++ % 30) / 30.0f, {}, ws, posed);
    FrameContent c = scene_frame(setup.scene, posed, draw);
    c.caption = "Walk  frame 1/30  t = 0.000 s";
    Image img = renderer.render(c, setup.settings);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(setup.triangles);
  state.SetLabel(renderer.gl_renderer());
}

void BM_Render640x480(benchmark::State& s) { run(s, false, false); }
void BM_PoseAndRender640x480(benchmark::State& s) { run(s, false, true); }
void BM_PoseAndRender640x480Skeleton(benchmark::State& s) { run(s, true, true); }
// Without the floor: what the grid and contact shading (64 contacts per floor pixel) cost.
void BM_Render640x480NoGround(benchmark::State& s) { run(s, false, false, false); }

// A textured glTF asset (the Fox: 576 triangles, one 1024×1024 JPEG base colour texture) posed
// and drawn each frame in its material: what sampling the sRGB texture costs (the decode and
// upload happen once, before the loop).
void BM_PoseAndRenderTexturedFox640x480(benchmark::State& state) {
  static const Scene fox = load_scene(ANIMKIT_BENCH_SHARED_DIR "/data/gltf/Fox.glb");
  const Clip* clip = &fox.clips[0];
  const std::vector<float> times = frame_times(0, clip->duration(), 30);
  const Bounds3 box = animation_bounds(fox, clip, times, {}, {});
  RenderSettings settings;
  settings.width = 640, settings.height = 480;
  settings.camera = frame_bounds(box, 640.0f / 480.0f);
  settings.ground = ground_for_bounds(box);
  Renderer renderer;
  TextureCache textures(fox);
  PoseWorkspace ws;
  PosedScene posed;
  pose_scene(fox, clip, 0.3f, {}, ws, posed);
  for (int i = 0; i < 3; ++i)
    benchmark::DoNotOptimize(renderer.render(scene_frame(fox, posed, {}, &textures), settings).rgb.data());
  int frame = 0;
  for (auto _ : state) {
    pose_scene(fox, clip, (frame++ % 30) / 30.0f, {}, ws, posed);
    Image img = renderer.render(scene_frame(fox, posed, {}, &textures), settings);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(renderer.gl_renderer());
}

void BM_EncodePng640x480(benchmark::State& state) {
  static Setup setup(640, 480);
  Renderer renderer;
  PoseWorkspace ws;
  PosedScene posed;
  pose_scene(setup.scene, setup.clip, 0.3f, {}, ws, posed);
  const Image img = renderer.render(scene_frame(setup.scene, posed, {}), setup.settings);
  for (auto _ : state) benchmark::DoNotOptimize(encode_png(img).data());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_Render640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_PoseAndRender640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_PoseAndRender640x480Skeleton)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_Render640x480NoGround)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_PoseAndRenderTexturedFox640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_EncodePng640x480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);

}  // namespace

BENCHMARK_MAIN();
