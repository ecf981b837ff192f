// The renderer against stored reference images of the project's own making, framing,
// determinism, animation output and bad input. Reference images are regenerated with
//   ANIMKIT_UPDATE_REFERENCE_IMAGES=1 build/tests/render_tests --gtest_filter='Reference*'
// (they are small, 160×120, and compared per pixel with a tolerance; see kTolerance).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "animkit/io/load.h"
#include "animkit/render/camera.h"
#include "animkit/render/font.h"
#include "animkit/render/image.h"
#include "animkit/render/renderer.h"
#include "animkit/render/scene_frame.h"
#include "animkit/render/video.h"
#include "animkit/scene/cage_rig.h"
#include "animkit/scene/procedural_character.h"
#include "test_support.h"

namespace animkit::render {
namespace {

using test::TempDir;

// A channel may differ by up to 24/255 (anti-aliasing and rounding across Mesa/LLVM
// versions), and up to 1% of the pixels may differ by more (edges shifting by a pixel).
constexpr int kTolerance = 24;
constexpr double kMaxFraction = 0.01;

bool update_requested() {
  const char* s = std::getenv("ANIMKIT_UPDATE_REFERENCE_IMAGES");
  return s && std::string(s) == "1";
}

/// A rendered scene at one time, framed over its whole first clip, as the CLI does.
struct Shot {
  Scene scene;
  RenderSettings settings;
  Bounds3 box;
  const Clip* clip = nullptr;
  SceneDrawOptions draw;
  PoseOptions pose;

  explicit Shot(Scene s, int w = 160, int h = 120, bool skeleton = false) : scene(std::move(s)) {
    clip = scene.clips.empty() ? nullptr : &scene.clips[0];
    draw.skeleton = skeleton;
    const double start = clip ? clip->start_time() : 0, length = clip ? clip->duration() : 0;
    std::vector<float> times = frame_times(start, length, 15);
    times.push_back(static_cast<float>(start + length));
    box = animation_bounds(scene, clip, times, pose, draw);
    settings.width = w, settings.height = h;
    settings.camera = frame_bounds(box, float(w) / float(h));
    settings.ground = ground_for_bounds(box);
  }
  Image render(Renderer& r, float t, const std::string& caption = "") const {
    PoseWorkspace ws;
    PosedScene posed;
    pose_scene(scene, clip, t, pose, ws, posed);
    TextureCache textures(scene);  // the materials' textures, as render draws them
    FrameContent c = scene_frame(scene, posed, draw, &textures);
    c.caption = caption;
    return r.render(c, settings);
  }
  Image background(Renderer& r) const { return r.render(FrameContent{}, settings); }
};

Renderer& shared_renderer() {
  static Renderer r;
  return r;
}

void check_against_reference(const Image& img, const std::string& name) {
  const std::string path = test::source_path("tests/render/reference/" + name);
  if (update_requested()) {
    save_png(img, path);
    GTEST_SKIP() << "updated " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing; run with ANIMKIT_UPDATE_REFERENCE_IMAGES=1";
  const Image ref = load_png(path);
  const ImageDifference d = compare_images(img, ref, kTolerance);
  ASSERT_TRUE(d.same_size) << name;
  EXPECT_LE(d.fraction_over_tolerance, kMaxFraction)
      << name << ": " << 100 * d.fraction_over_tolerance << "% of pixels differ by more than " << kTolerance << " (max "
      << d.max_channel_difference << ", mean " << d.mean_channel_difference << ")";
  if (d.fraction_over_tolerance > kMaxFraction)
    save_png(img, (std::filesystem::temp_directory_path() / ("actual-" + name)).string());
}

// ------------------------------------------------------------------------------------------
// Reference images.

TEST(ReferenceImages, BuiltInCharacterWalking) {
  Shot shot(make_procedural_character(), 160, 120, /*skeleton=*/true);
  check_against_reference(shot.render(shared_renderer(), 0.25f, "Walk t=0.25"), "character_walk_t0.25.png");
}

TEST(ReferenceImages, BuiltInCharacterWireframe) {
  Shot shot(make_procedural_character());
  shot.settings.wireframe = true;
  check_against_reference(shot.render(shared_renderer(), 0.6f), "character_wireframe_t0.60.png");
}

TEST(ReferenceImages, CesiumManGltf) {
  const std::string path = test::gltf_asset("CesiumMan.glb");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not there";
  Shot shot(load_scene(path));
  check_against_reference(shot.render(shared_renderer(), 0.5f), "cesiumman_t0.50.png");
}

TEST(ReferenceImages, FoxGltfWithSkeleton) {
  const std::string path = test::gltf_asset("Fox.glb");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not there";
  Shot shot(load_scene(path), 160, 120, true);
  check_against_reference(shot.render(shared_renderer(), 0.4f), "fox_skeleton_t0.40.png");
}

// ------------------------------------------------------------------------------------------
// Framing, determinism.

TEST(Framing, EveryFrameOfTheWalkIsInViewAndFillsIt) {
  Shot shot(make_procedural_character(), 200, 150);
  Renderer& r = shared_renderer();
  const Image bg = shot.background(r);
  int tallest = 0;
  for (float t = 0; t <= 1.0f; t += 0.125f) {
    const PixelBox box = foreground_box(shot.render(r, t), bg, 12);
    ASSERT_FALSE(box.empty()) << "t = " << t;
    // Inside the image with a border: the auto camera keeps the whole clip in view.
    EXPECT_GE(box.x0, 2) << t;
    EXPECT_GE(box.y0, 2) << t;
    EXPECT_LE(box.x1, 200 - 3) << t;
    EXPECT_LE(box.y1, 150 - 3) << t;
    tallest = std::max(tallest, box.y1 - box.y0 + 1);
  }
  // ... and is not a speck: the figure spans most of the image height at some time.
  EXPECT_GE(tallest, 150 / 2);
}

TEST(Framing, ObjectIsWhereTheCameraProjectsIt) {
  Shot shot(make_procedural_character(), 160, 120);
  Renderer& r = shared_renderer();
  PoseWorkspace ws;
  PosedScene posed;
  pose_scene(shot.scene, shot.clip, 0.5f, {}, ws, posed);
  Bounds3 now;
  for (const PosedMesh& m : posed.meshes)
    for (const PosedPrimitive& p : m.primitives) now.add(p.positions);
  // The projected box of the pose bounds the pixels that changed (plus anti-aliasing).
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? now.hi.x() : now.lo.x(), (i & 2) ? now.hi.y() : now.lo.y(),
                 (i & 4) ? now.hi.z() : now.lo.z());
    const Eigen::Vector3f px = project_to_pixel(shot.settings.camera, 160, 120, c);
    x0 = std::min(x0, px.x()), y0 = std::min(y0, px.y()), x1 = std::max(x1, px.x()), y1 = std::max(y1, px.y());
  }
  shot.settings.draw_ground = false;  // contact shading lies outside the mesh's box
  const PixelBox box = foreground_box(shot.render(r, 0.5f), shot.background(r), 12);
  ASSERT_FALSE(box.empty());
  EXPECT_GE(box.x0, x0 - 2);
  EXPECT_GE(box.y0, y0 - 2);
  EXPECT_LE(box.x1, x1 + 2);
  EXPECT_LE(box.y1, y1 + 2);
  EXPECT_GT(box.count, 500);
}

TEST(Determinism, TwoRunsGiveIdenticalImages) {
  Shot shot(make_procedural_character(), 160, 120, true);
  const Image a = shot.render(shared_renderer(), 0.3f, "caption");
  const Image b = shot.render(shared_renderer(), 0.3f, "caption");
  Renderer fresh;  // a new context, too
  const Image c = shot.render(fresh, 0.3f, "caption");
  EXPECT_TRUE(a == b);
  EXPECT_TRUE(a == c);
  // And the PNG bytes, so files are reproducible.
  EXPECT_EQ(encode_png(a), encode_png(c));
}

TEST(Determinism, TwoProcessesWriteIdenticalFiles) {
  TempDir dir;
  const std::string glb = dir.file("c.glb");
  ASSERT_EQ(test::run_cli("demo --out " + test::shell_quote(dir.path().string())).exit_code, 0);
  for (const char* name : {"a.png", "b.png"}) {
    const auto r = test::run_cli("render " + test::shell_quote(dir.file("character.glb")) +
                                 " --time 0.4 --size 120x90 --bones --out " + test::shell_quote(dir.file(name)));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(test::read_bytes(dir.file("a.png")), test::read_bytes(dir.file("b.png")));
}

// ------------------------------------------------------------------------------------------
// Content.

TEST(Content, MarkersAndSolvedLinesAreDrawn) {
  Shot shot(make_procedural_character(), 160, 120);
  Renderer& r = shared_renderer();
  FrameContent c;
  const Vec3 mid = shot.box.center();
  c.markers.names = {"A", "B", "gap"};
  c.markers.positions = {mid, mid + Vec3(0.2f, 0.3f, 0), mid};
  c.markers.valid = {true, true, false};
  c.markers.solved = {mid + Vec3(0, 0.2f, 0), mid + Vec3(0.2f, 0.1f, 0), mid};
  const Image with = r.render(c, shot.settings);
  const Image without = r.render(FrameContent{}, shot.settings);
  const Eigen::Vector3f p = project_to_pixel(shot.settings.camera, 160, 120, mid);
  const Rgb px = with.pixel(int(p.x()), int(p.y()));
  EXPECT_GT(px.b, px.r + 40) << "a marker is a blue dot";
  EXPECT_GT(foreground_box(with, without, 12).count, 20);
}

TEST(Content, SkeletonOnlySceneIsDrawnAsBones) {
  // A BVH-like scene: nodes only, no mesh: the skeleton is drawn anyway.
  Scene s = make_procedural_character();
  s.meshes.clear();
  s.skins.clear();
  for (Node& n : s.nodes) n.mesh = -1, n.skin = -1;
  Shot shot(std::move(s));
  Renderer& r = shared_renderer();
  EXPECT_GT(foreground_box(shot.render(r, 0), shot.background(r), 12).count, 100);
}

TEST(Content, MeshWithoutNormalsGetsSmoothNormals) {
  const std::vector<float> p = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<uint32_t> i = {0, 1, 2};
  const std::vector<float> n = smooth_normals(p, i);
  ASSERT_EQ(n.size(), 9u);
  for (int v = 0; v < 3; ++v) EXPECT_NEAR(n[3 * v + 2], 1.0f, 1e-6f);
}

TEST(Content, CageRigsHideTheirCageUnlessAskedThenDrawItsEdges) {
  CagePoints cage, sphere;
  CageFaces cf, sf;
  box_cage(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), 1, cage, cf);
  // An octahedron inside the cage as the mesh.
  sphere.resize(6, 3);
  sphere << 0.5, 0, 0, -0.5, 0, 0, 0, 0.5, 0, 0, -0.5, 0, 0, 0, 0.5, 0, 0, -0.5;
  const std::vector<uint32_t> tris = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  const Scene s = make_cage_rig(sphere.cast<float>(), tris, cage, cf, CageMethod::MeanValue, {0.0f, 1.0f},
                                {cage, 1.5 * cage}, "cage", 1);
  PoseWorkspace ws;
  PosedScene posed;
  pose_scene(s, &s.clips[0], 1.0f, {}, ws, posed);
  SceneDrawOptions o;
  FrameContent f = scene_frame(s, posed, o);
  ASSERT_EQ(f.meshes.size(), 1u);
  EXPECT_FALSE(f.meshes[0].edges_only);
  EXPECT_NEAR(f.meshes[0].positions[0], 0.75f, 1e-5f);  // the mesh, scaled with its cage
  o.cages = true;
  f = scene_frame(s, posed, o);
  ASSERT_EQ(f.meshes.size(), 2u);
  EXPECT_TRUE(f.meshes[1].edges_only);
  EXPECT_EQ(f.meshes[1].indices.size(), static_cast<size_t>(cf.size()));
  // Drawn: the edges add foreground pixels around the mesh.
  Renderer& r = shared_renderer();
  RenderSettings st;
  st.width = 160, st.height = 120;
  const std::vector<float> t1{1.0f};
  st.camera = frame_bounds(animation_bounds(s, &s.clips[0], t1, {}, o), 160.0f / 120.0f);
  const Image with = r.render(f, st);
  f.meshes.pop_back();
  const Image without = r.render(f, st);
  EXPECT_GT(compare_images(with, without, 24).fraction_over_tolerance, 0.01);
}

// ------------------------------------------------------------------------------------------
// Pieces: camera, sizes, font, images.

TEST(Camera, FramedBoxCornersAreInsideTheView) {
  Bounds3 b;
  b.add(Vec3(-1, 0, -3));
  b.add(Vec3(2, 1.8f, 4));
  for (float aspect : {0.5f, 1.0f, 16.0f / 9}) {
    const Camera c = frame_bounds(b, aspect);
    const int h = 100, w = int(100 * aspect);
    for (int i = 0; i < 8; ++i) {
      const Vec3 q((i & 1) ? b.hi.x() : b.lo.x(), (i & 2) ? b.hi.y() : b.lo.y(), (i & 4) ? b.hi.z() : b.lo.z());
      const Eigen::Vector3f px = project_to_pixel(c, w, h, q);
      EXPECT_GE(px.x(), -0.01f);
      EXPECT_LE(px.x(), w + 0.01f);
      EXPECT_GE(px.y(), -0.01f);
      EXPECT_LE(px.y(), h + 0.01f);
      EXPECT_GT(px.z(), 0.0f);
      EXPECT_LT(px.z(), 1.0f);
    }
  }
}

TEST(Camera, ParsesEyeTargetUpAndRejectsNonsense) {
  const Camera c = parse_camera("0,1.5,4/0,1,0");
  EXPECT_EQ(c.eye, Vec3(0, 1.5f, 4));
  EXPECT_EQ(c.up, Vec3::UnitY());
  EXPECT_EQ(parse_camera("1,2,3/0,0,0/0,0,1").up, Vec3::UnitZ());
  test::expect_input_error([] { parse_camera("1,2/0,0,0"); }, {"--camera", "EX,EY,EZ"});
  test::expect_input_error([] { parse_camera("1,2,3/1,2,3"); }, {"same point"});
  test::expect_input_error([] { parse_camera("0,5,0/0,0,0/0,1,0"); }, {"parallel"});
  test::expect_input_error([] { parse_camera("a,b,c/0,0,0"); }, {"--camera"});
}

TEST(Sizes, ZeroHugeAndMalformedSizesAreClearErrors) {
  EXPECT_EQ(parse_image_size("640x480"), std::make_pair(640, 480));
  test::expect_input_error([] { parse_image_size("0x480"); }, {"--size", "out of range"});
  test::expect_input_error([] { parse_image_size("100000x480"); }, {"--size", "out of range"});
  test::expect_input_error([] { parse_image_size("640"); }, {"--size", "WIDTHxHEIGHT"});
  test::expect_input_error([] { parse_image_size("-5x5"); }, {"--size"});
  RenderSettings s;
  s.width = 0;
  test::expect_input_error([&] { shared_renderer().render({}, s); }, {"out of range"});
  s.width = kMaxImageSide + 1;
  test::expect_input_error([&] { shared_renderer().render({}, s); }, {"out of range"});
}

TEST(Font, DrawsInsideTheImageAndMeasuresText) {
  EXPECT_EQ(text_width("ab", 1), 11);
  EXPECT_EQ(text_width("", 3), 0);
  Image img(40, 12, {255, 255, 255});
  draw_text(img, 1, 1, "Hi 0.5s", {0, 0, 0});
  draw_text(img, 35, 8, "clipped", {0, 0, 0});  // must not write outside
  long dark = 0;
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 40; ++x) dark += img.pixel(x, y).r < 128;
  EXPECT_GT(dark, 20);
}

TEST(Images, PngRoundTripsAndUnwritablePathLeavesNothing) {
  TempDir dir;
  Image img(7, 5, {10, 20, 30});
  img.set(3, 2, {200, 100, 50});
  save_png(img, dir.file("x.png"));
  EXPECT_TRUE(load_png(dir.file("x.png")) == img);
  test::expect_input_error([&] { save_png(img, dir.file("missing/x.png")); }, {"cannot write"});
  EXPECT_EQ(dir.list(), std::vector<std::string>{"x.png"});
  test::expect_input_error([&] { load_png(dir.file("x.png.nope")); }, {"cannot open"});
  const ImageDifference d = compare_images(img, Image(7, 5, {10, 20, 30}), 10);
  EXPECT_NEAR(d.fraction_over_tolerance, 1.0 / 35, 1e-12);
  EXPECT_EQ(d.max_channel_difference, 190);
}

// ------------------------------------------------------------------------------------------
// Animated output.

TEST(Video, UnknownExtensionAndUnwritablePathAreErrorsBeforeRendering) {
  TempDir dir;
  test::expect_input_error([&] { VideoWriter(dir.file("x.avi"), 16, 16, 10); }, {"unknown extension", ".avi"});
  test::expect_input_error([&] { VideoWriter(dir.file("no/x.gif"), 16, 16, 10); }, {"cannot write"});
  test::expect_input_error([&] { VideoWriter(dir.file("x.gif"), 0, 16, 10); }, {"out of range"});
  test::expect_input_error([&] { VideoWriter(dir.file("x.gif"), 16, 16, 0); }, {"--fps"});
  EXPECT_TRUE(dir.list().empty());
}

TEST(Video, WritesGifAndMp4AndCleansUpWhenAbandoned) {
  if (!ffmpeg_problem().empty()) GTEST_FAIL() << ffmpeg_problem();
  TempDir dir;
  Shot shot(make_procedural_character(), 64, 48);
  Renderer& r = shared_renderer();
  for (const char* name : {"w.gif", "w.mp4"}) {
    VideoWriter v(dir.file(name), 64, 48, 10);
    for (float t = 0; t < 0.5f; t += 0.1f) v.add_frame(shot.render(r, t));
    v.finish();
    EXPECT_EQ(v.frames(), 5);
  }
  const auto gif = test::read_bytes(dir.file("w.gif"));
  ASSERT_GT(gif.size(), 6u);
  EXPECT_EQ(std::string(gif.begin(), gif.begin() + 6), "GIF89a");
  const auto mp4 = test::read_bytes(dir.file("w.mp4"));
  ASSERT_GT(mp4.size(), 12u);
  EXPECT_EQ(std::string(mp4.begin() + 4, mp4.begin() + 8), "ftyp");
  {
    VideoWriter abandoned(dir.file("gone.gif"), 64, 48, 10);
    abandoned.add_frame(Image(64, 48));
    test::expect_input_error([&] { abandoned.add_frame(Image(8, 8)); }, {"frame size"});
  }
  EXPECT_EQ(dir.list(), (std::vector<std::string>{"w.gif", "w.mp4"}));
}

TEST(FrameTimes, CountsAndErrors) {
  EXPECT_EQ(frame_times(0, 1, 30).size(), 30u);
  EXPECT_EQ(frame_times(0, 0, 30).size(), 1u);
  EXPECT_FLOAT_EQ(frame_times(0.5, 1, 4)[1], 0.75f);
  test::expect_input_error([] { frame_times(0, 1, 0); }, {"--fps"});
  test::expect_input_error([] { frame_times(0, -1, 10); }, {"--duration"});
  test::expect_input_error([] { frame_times(0, 1e9, 1000); }, {"limit"});
  EXPECT_EQ(frame_caption("Walk", 3, 30, 0.1), "Walk  frame 3/30  t = 0.100 s");
}

}  // namespace
}  // namespace animkit::render
