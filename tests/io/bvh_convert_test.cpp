// animkit convert with BVH: BVH → glTF is valid (Khronos validator) and poses like the BVH at
// every frame; --scale and --up do what they say; errors exit 1 naming the line.
#include <gtest/gtest.h>

#include "../test_support.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/pose.h"

using namespace animkit;
using test::shell_quote;
using test::TempDir;

namespace {

std::vector<Mat4> node_worlds(const Scene& s, float t) {
  PoseWorkspace ws;
  PosedScene out;
  PoseOptions o;
  o.meshes = false;
  pose_scene(s, s.clips.empty() ? nullptr : &s.clips[0], t, o, ws, out);
  return out.node_world;
}

}  // namespace

TEST(BvhConvert, ToGlbIsValidAndPosesIdenticallyAtEveryFrame) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  for (const char* rel : {"data/bvh/bandai-namco/dataset-1_walk_normal_001.bvh", "data/bvh/bvh-python/test_freebvh.bvh",
                          "data/bvh/fairmotion/sinusoidal.bvh"}) {
    const std::string in = test::shared_path(rel), out = dir.file("out.glb");
    const test::CommandResult r = test::run_cli("convert " + shell_quote(in) + " " + shell_quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    int code = -1;
    const std::string report =
        test::command_stdout("node " + shell_quote(test::source_path("tools/reference/validate.mjs")) + " " +
                                 shell_quote(out) + " 2>/dev/null",
                             &code);
    const nlohmann::json v = nlohmann::json::parse(report);
    EXPECT_EQ(v["numErrors"], 0) << rel << v.dump(1);
    const BvhData b = load_bvh(in);
    const Scene bs = bvh_to_scene(b, "clip");
    EXPECT_EQ(v["numWarnings"], 0) << rel << v.dump(1);
    const Scene gs = load_gltf(out);
    // The joints, then the stick figure's holder (a root with the skinned mesh).
    ASSERT_EQ(gs.nodes.size(), bs.nodes.size() + 1);
    for (size_t i = 0; i < bs.nodes.size(); ++i) EXPECT_EQ(gs.nodes[i].name, bs.nodes[i].name);
    EXPECT_EQ(gs.nodes.back().mesh, 0);
    EXPECT_EQ(gs.nodes.back().skin, 0);
    double worst = 0, size = 1;
    for (int f = 0; f < b.frame_count(); ++f) {
      const float t = static_cast<float>(f * b.frame_time);
      const auto a = node_worlds(bs, t), g = node_worlds(gs, t);
      for (size_t i = 0; i < a.size() && i < bs.nodes.size(); ++i) {
        size = std::max(size, static_cast<double>(a[i].block<3, 1>(0, 3).norm()));
        worst = std::max(worst, static_cast<double>((a[i] - g[i]).cwiseAbs().maxCoeff()));
      }
    }
    EXPECT_LT(worst, 1e-5 * size) << rel;
  }
}

TEST(BvhConvert, ScaleAndUpAxis) {
  TempDir dir;
  const std::string in = test::shared_path("data/bvh/cmu/01_01.bvh");
  ASSERT_EQ(test::run_cli("convert " + shell_quote(in) + " " + shell_quote(dir.file("a.bvh")) + " --scale 0.5 --up z")
                .exit_code,
            0);
  const Scene a = bvh_to_scene(load_bvh(in), "c"), b = bvh_to_scene(load_bvh(dir.file("a.bvh")), "c");
  // Every joint: p' = 0.5 · Rx(−90°) · p.
  const Eigen::Matrix3f R = Eigen::AngleAxisf(-static_cast<float>(EIGEN_PI) / 2, Vec3::UnitX()).toRotationMatrix();
  for (float t : {0.0f, 1.0f, 7.5f}) {
    const auto wa = node_worlds(a, t), wb = node_worlds(b, t);
    for (size_t i = 0; i < wa.size(); ++i) {
      const Vec3 want = 0.5f * (R * wa[i].block<3, 1>(0, 3).eval());
      EXPECT_LT((wb[i].block<3, 1>(0, 3) - want).norm(), 4e-3f) << i << " at " << t;  // 1e-4 of the ~40-unit skeleton
    }
  }
}

TEST(BvhConvert, ResampleAndTrim) {
  TempDir dir;
  const std::string in =
      test::shared_path("data/bvh/bandai-namco/dataset-1_walk_normal_001.bvh");  // 195 frames at 30 fps
  ASSERT_EQ(
      test::run_cli("convert " + shell_quote(in) + " " + shell_quote(dir.file("b.bvh")) + " --fps 60 --start 1 --end 3")
          .exit_code,
      0);
  const BvhData b = load_bvh(dir.file("b.bvh"));
  EXPECT_EQ(b.frame_count(), 121);
  EXPECT_NEAR(b.frame_time, 1.0 / 60, 1e-6);
  EXPECT_EQ(b.channel_count, load_bvh(in).channel_count);  // the input's layout is kept
  const Scene src = bvh_to_scene(load_bvh(in), "c"), out = bvh_to_scene(b, "c");
  const auto w0 = node_worlds(src, 1.5f), w1 = node_worlds(out, 0.5f);
  for (size_t i = 0; i < w0.size(); ++i) EXPECT_LT((w0[i].block<3, 1>(0, 3) - w1[i].block<3, 1>(0, 3)).norm(), 0.05f);
}

TEST(BvhConvert, ErrorsExitOneNamingTheLineAndWriteNothing) {
  TempDir dir;
  test::write_text(dir.file("bad.bvh"),
                   "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
                   "Frames: 1\nFrame Time: 0.1\n1 2\n");
  const test::CommandResult r =
      test::run_cli("convert " + shell_quote(dir.file("bad.bvh")) + " " + shell_quote(dir.file("out.glb")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.bvh: line 10: frame 0 has 2 numbers"), std::string::npos) << r.err;
  EXPECT_EQ(dir.list().size(), 1u);  // only bad.bvh: no output, no temporary
  const test::CommandResult p = test::run_cli("pose " + shell_quote(dir.file("bad.bvh")) + " --frame 0 --json");
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_EQ(test::run_cli("info").exit_code, 2);
}

// glTF → BVH restores what the BVH listed: each joint's channels (kept in node extras) and
// the Frame Time to the last digit (kept in the animation's extras).
TEST(BvhConvert, BackFromGltfRestoresChannelOrdersAndTheFrameTime) {
  TempDir dir;
  for (const char* rel : {"data/bvh/cmu/01_01.bvh", "data/bvh/assimp/Boxing_Toes.bvh", "data/bvh/fairmotion/sinusoidal.bvh",
                          "data/bvh/bvh-python/test_freebvh.bvh"}) {
    SCOPED_TRACE(rel);
    const std::string in = test::shared_path(rel), mid = dir.file("mid.glb"), back = dir.file("back.bvh");
    ASSERT_EQ(test::run_cli("convert " + shell_quote(in) + " " + shell_quote(mid)).exit_code, 0);
    const test::CommandResult r = test::run_cli("convert " + shell_quote(mid) + " " + shell_quote(back));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const BvhData a = load_bvh(in), b = load_bvh(back);
    EXPECT_EQ(b.frame_time, a.frame_time);
    EXPECT_EQ(b.frame_count(), a.frame_count());
    ASSERT_EQ(b.joints.size(), a.joints.size());  // the stick figure is no joint
    for (size_t j = 0; j < a.joints.size(); ++j) {
      EXPECT_EQ(b.joints[j].end_site, a.joints[j].end_site) << j;
      if (a.joints[j].end_site) continue;
      EXPECT_EQ(b.joints[j].name, a.joints[j].name);
      EXPECT_EQ(b.joints[j].channels, a.joints[j].channels) << a.joints[j].name;
    }
  }
}

TEST(BvhConvert, NoMeshWritesTheBareSkeleton) {
  TempDir dir;
  const std::string in = test::shared_path("data/bvh/cmu/01_01.bvh"), out = dir.file("bare.gltf");
  const test::CommandResult r = test::run_cli("convert " + shell_quote(in) + " " + shell_quote(out) + " --no-mesh");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(out);
  EXPECT_FALSE(j.contains("meshes"));
  EXPECT_FALSE(j.contains("skins"));
  EXPECT_EQ(j["nodes"].size(), load_bvh(in).joints.size());
}

// Blender (Debian's, headless) imports the BVH's glTF as an armature with a skinned mesh and an
// action, not as a cloud of empties.
TEST(BvhConvert, BlenderImportsAnArmatureWithASkinnedMeshAndAnAction) {
  if (std::system("command -v blender >/dev/null 2>&1") != 0) {
    if (test::skip_reference_requested()) GTEST_SKIP() << "blender is not installed";
    FAIL() << "blender is not on PATH (scripts/setup-deps.sh --with-test-tools installs it)";
  }
  TempDir dir;
  const std::string in = test::shared_path("data/bvh/cmu/01_01.bvh"), out = dir.file("cmu.glb");
  ASSERT_EQ(test::run_cli("convert " + shell_quote(in) + " " + shell_quote(out)).exit_code, 0);
  const std::string cmd = "blender -b --factory-startup --python-exit-code 2 --python " +
                          shell_quote(test::source_path("tools/reference/blender_import.py")) + " -- " + shell_quote(out) +
                          " " + shell_quote(dir.file("report.json")) + " >" + shell_quote(dir.file("log")) + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << test::read_text(dir.file("log"));
  const nlohmann::json rep = test::read_json(dir.file("report.json"));
  ASSERT_EQ(rep["armatures"].size(), 1u) << rep.dump(1);
  EXPECT_GE(rep["armatures"][0]["bones"].get<int>(), 31);
  ASSERT_EQ(rep["meshes"].size(), 1u) << rep.dump(1);
  EXPECT_EQ(rep["meshes"][0]["armature"], rep["armatures"][0]["name"]);
  EXPECT_GE(rep["meshes"][0]["vertex_groups"].get<int>(), 30);
  EXPECT_EQ(rep["meshes"][0]["materials"], nlohmann::json::array({"animkit_bones"}));
  ASSERT_GE(rep["actions"].size(), 1u);
  // CMU 01_01: 2752 frames at 120 frames/s: the action spans them (Blender's 24 frames/s scene).
  EXPECT_GT(rep["actions"][0]["end"].get<double>() - rep["actions"][0]["start"].get<double>(), 500.0);
}
